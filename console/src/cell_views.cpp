#include "console/cell_views.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "geometry/kinematics.h"
#include "planning/object_carry.h"
#include "planning/placement_planner.h"
#include "planning/stable_poses.h"

namespace cellplan::console {

using nlohmann::json;

namespace {

// Millimetre-and-better precision is all a picture needs; shorter numbers load faster.
double round4(double x) { return std::round(x * 1e4) / 1e4; }

json meshView(const geometry::TriangleMesh& mesh, const geometry::Pose& T = geometry::Pose::Identity()) {
  std::vector<double> positions;
  positions.reserve(mesh.vertices.size() * 3);
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d p = T * v;
    positions.insert(positions.end(), {round4(p.x()), round4(p.y()), round4(p.z())});
  }
  std::vector<int> indices;
  indices.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) indices.insert(indices.end(), {t.x(), t.y(), t.z()});
  return {{"positions", positions}, {"indices", indices}};
}

std::vector<double> point(const Eigen::Vector3d& p) { return {round4(p.x()), round4(p.y()), round4(p.z())}; }

// The object's faces it can be put down on, as the axis of its frame that points down (what the
// planner's target takes), for the operator's choice.
json faceChoices(const planning::ObjectModel& object) {
  const std::vector<planning::StablePose> poses = planning::stablePoses(object);
  json faces = json::array();
  for (const planning::NamedFace& face : planning::namedFaces()) {
    planning::PlacementTarget target;  // the planner's own test of a face, with its tolerance
    target.face_down = face.down;
    const auto pose = std::find_if(poses.begin(), poses.end(), [&](const auto& p) { return target.wantsFaceOf(p); });
    if (pose != poses.end()) faces.push_back({{"down", face.name}, {"less_stable", pose->less_stable}});
  }
  return faces;
}

}  // namespace

std::vector<double> poseArray(const geometry::Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d& p = T.translation();
  return {round4(p.x()), round4(p.y()), round4(p.z()), round4(q.x()), round4(q.y()), round4(q.z()), round4(q.w())};
}

json sceneView(const geometry::Scene& scene, const planning::ObjectModel& object, const geometry::Pose& initial) {
  json surfaces = json::array();
  for (const auto& s : scene.support_surfaces) {
    json polygon = json::array();
    for (const auto& p : s.polygon) polygon.push_back(point(p));
    surfaces.push_back({{"id", s.id},
                        {"height", round4(s.height)},
                        {"area_m2", round4(s.area_m2)},
                        {"normal", point(s.normal)},
                        {"polygon", polygon}});
  }
  json obstacles = json::array();
  for (const auto& o : scene.obstacles)
    obstacles.push_back({{"id", o.id}, {"kind", o.kind}, {"mesh", meshView(*o.mesh)}});
  // The objects perceived, their meshes in the scene's frame (they are among the obstacles too).
  json objects = json::array();
  for (const auto& o : scene.objects) {
    geometry::TriangleMesh in_scene = *o.mesh;
    for (auto& v : in_scene.vertices) v = o.pose * v;
    objects.push_back({{"id", o.id}, {"support", o.support}, {"size", point(o.size)}, {"mesh", meshView(in_scene)}});
  }
  return {{"frame", scene.frame},
          {"up", point(scene.up)},
          {"support_surfaces", surfaces},
          {"obstacles", obstacles},
          {"objects", objects},
          {"object",
           {{"name", object.name},
            {"mesh", meshView(*object.mesh)},
            {"pose", poseArray(initial)},
            {"faces", faceChoices(object)}}}};
}

std::string displayCloud(const perception::PointCloud& cloud, std::size_t max_points) {
  std::vector<Eigen::Vector3f> valid;
  valid.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (p.allFinite()) valid.push_back(p);
  // Coarsen the grid until few enough cells are filled: the first point in a cell stands for it.
  std::vector<Eigen::Vector3f> kept = valid;
  for (float cell = 0.005f; kept.size() > max_points; cell *= 1.5f) {
    std::unordered_map<std::uint64_t, std::size_t> seen;
    seen.reserve(valid.size());
    kept.clear();
    for (const auto& p : valid) {
      const auto key = [&](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) & 0x1fffff);
      };
      const std::uint64_t k = key(p.x()) | key(p.y()) << 21 | key(p.z()) << 42;
      if (seen.emplace(k, kept.size()).second) kept.push_back(p);
    }
  }
  std::string bytes(kept.size() * 3 * sizeof(float), '\0');
  std::memcpy(bytes.data(), kept.data(), bytes.size());  // Eigen::Vector3f is three packed floats
  return bytes;
}

json robotView(const geometry::RobotModel& robot) {
  json links = json::array();
  for (const auto& link : robot.links()) {
    if (link.collision.empty()) continue;
    json shapes = json::array();
    for (const auto& shape : link.collision) {
      json s{{"pose", poseArray(shape.pose)}};
      std::visit(
          [&](const auto& g) {
            using G = std::decay_t<decltype(g)>;
            if constexpr (std::is_same_v<G, geometry::Box>) s["type"] = "box", s["size"] = point(g.size);
            if constexpr (std::is_same_v<G, geometry::Sphere>) s["type"] = "sphere", s["radius"] = g.radius;
            if constexpr (std::is_same_v<G, geometry::Cylinder>)
              s["type"] = "cylinder", s["radius"] = g.radius, s["length"] = g.length;
            if constexpr (std::is_same_v<G, geometry::Capsule>)
              s["type"] = "capsule", s["radius"] = g.radius, s["length"] = g.length;
            if constexpr (std::is_same_v<G, geometry::Mesh>) s["type"] = "mesh", s["mesh"] = meshView(*g.mesh);
          },
          shape.geometry);
      shapes.push_back(s);
    }
    links.push_back({{"name", link.name}, {"shapes", shapes}});
  }
  json joints = json::array();
  for (int v = 0; v < robot.variableCount(); ++v) joints.push_back(robot.variableName(v));
  return {{"name", robot.name()},
          {"links", links},
          {"rest", linkPoses(robot, robot.defaultConfiguration())},
          {"joints", joints}};
}

std::vector<double> linkPoses(const geometry::RobotModel& robot, const Eigen::VectorXd& q) {
  geometry::KinematicsData kinematics(robot);
  geometry::forwardKinematics(robot, q, kinematics);
  std::vector<double> out;
  for (std::size_t i = 0; i < robot.links().size(); ++i) {
    if (robot.links()[i].collision.empty()) continue;
    const auto pose = poseArray(kinematics.linkPoses()[i]);
    out.insert(out.end(), pose.begin(), pose.end());
  }
  return out;
}

json timelineView(const geometry::RobotModel& robot, const planning::Plan& plan, const execution::TimedPlan& timed,
                  const geometry::Pose& T_world_object_initial, double frame_step) {
  json steps = json::array(), links = json::array(), object = json::array();
  planning::ObjectCarry carry(robot, T_world_object_initial);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const execution::TimedStep& step = timed.steps.at(i);
    steps.push_back({{"kind", planning::toString(plan.steps[i].kind)},
                     {"arm", plan.steps[i].arm},
                     {"start", step.start},
                     {"duration", step.path.duration()},
                     {"frame", links.size()}});
    for (const auto& [t, q] : step.path.sample(frame_step)) {
      links.push_back(linkPoses(robot, q));
      object.push_back(poseArray(carry.at(q)));
    }
    carry.finish(plan.steps[i]);
  }
  return {{"steps", steps},
          {"duration", timed.duration()},
          {"frames", {{"step", frame_step}, {"links", links}, {"object", object}}}};
}

}  // namespace cellplan::console

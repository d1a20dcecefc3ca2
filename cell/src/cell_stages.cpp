#include "cell/cell_stages.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <sstream>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/robot_loader.h"
#include "planning/grasp_reachability.h"
#include "planning/stable_poses.h"

namespace cellplan::cell {
namespace {

// The perceived cell sees the object to be moved as an obstacle (and its top as a surface):
// what lies mostly (half its box or more) within the box of the object's hull at its initial
// pose, grown by 2 cm for the reconstruction's margins and noise, is the object and is dropped.
// The unknown space loses that box too: the object is known to fill its inside, and the part of
// its own shadow within 2 cm of it is the reconstruction's margin; beyond, the shadow stays.
int dropTheObject(geometry::Scene& scene, const planning::ObjectModel& object, const geometry::Pose& pose) {
  Eigen::AlignedBox3d box;
  for (const auto& v : object.hull.vertices) box.extend(pose * v);
  box.min() -= Eigen::Vector3d::Constant(0.02);
  box.max() += Eigen::Vector3d::Constant(0.02);
  const auto mostlyInside = [&](const std::vector<Eigen::Vector3d>& points) {
    Eigen::AlignedBox3d own;
    for (const auto& p : points) own.extend(p);
    const Eigen::AlignedBox3d common = own.intersection(box);
    // Flat things (a surface's polygon) are measured by area, in x and y.
    const auto measure = [](const Eigen::AlignedBox3d& b) {
      if (b.isEmpty()) return 0.0;
      const Eigen::Vector3d d = b.sizes().cwiseMax(1e-3);
      return d.x() * d.y() * d.z();
    };
    return measure(own) > 0 && measure(common) >= 0.5 * measure(own);
  };
  const std::size_t before = scene.obstacles.size() + scene.support_surfaces.size();
  std::erase_if(scene.obstacles,
                [&](const geometry::Obstacle& o) { return o.kind != "unknown" && mostlyInside(o.mesh->vertices); });
  for (geometry::Obstacle& o : scene.obstacles)
    if (o.kind == "unknown") o = geometry::withoutBox(o, box);
  std::erase_if(scene.support_surfaces, [&](const geometry::SupportSurface& s) { return mostlyInside(s.polygon); });
  return static_cast<int>(before - scene.obstacles.size() - scene.support_surfaces.size());
}

// Where a virtual HiroNX stands at a table seen by a camera of unknown pose: facing the largest
// support surface from the camera's side, WAIST 0.22 m above its top and 0.15 m back from its
// near edge (as in the paper's cell). T_waist_scene.
geometry::Pose robotAtTable(const geometry::Scene& scene) {
  const geometry::SupportSurface* largest = scene.largestSurface();
  if (!largest) throw geometry::InputError("--robot-at auto: no support surface to stand the robot at");
  const geometry::SupportSurface& table = *largest;
  const Eigen::Vector3d up = table.normal.normalized();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& v : table.polygon) centre += v;
  centre /= static_cast<double>(table.polygon.size());
  const Eigen::Vector3d camera = Eigen::Vector3d::Zero();  // the scene is in the camera frame
  Eigen::Vector3d forward = centre - camera;
  forward -= forward.dot(up) * up;
  if (forward.norm() < 1e-6) forward = up.unitOrthogonal();
  forward.normalize();
  double reach_back = 0;
  for (const auto& v : table.polygon) reach_back = std::max(reach_back, (centre - v).dot(forward));
  const Eigen::Vector3d waist = centre - (reach_back + 0.15) * forward + 0.22 * up;
  geometry::Pose T_scene_waist = geometry::Pose::Identity();
  T_scene_waist.linear() << forward, up.cross(forward), up;
  T_scene_waist.translation() = waist;
  return T_scene_waist.inverse();
}

// Two free spots on the table for a demonstration task: where the object stands for the right
// hand to take, and, at least 15 cm away, where either hand can put it.
void chooseDemoTask(const geometry::Scene& scene, const std::shared_ptr<const geometry::RobotModel>& robot,
                    planning::Task& task) {
  geometry::CollisionWorld world(robot, geometry::environmentOf(scene));
  const planning::ObjectModel object = planning::loadObject(task.object_mesh, task.object);
  const planning::PlacementPlanner planner(object, planning::stablePoses(object), scene, world);
  // robotAtTable has checked there is a table.
  std::vector<planning::Placement> spots = planner.onSurface(*scene.largestSurface());
  for (std::size_t i = 0; i < spots.size(); ++i) spots[i].id = static_cast<int>(i);
  planning::GraspReachRequest reach;
  reach.seed = robot->defaultConfiguration();
  std::vector<planning::Grasp> grasps =
      planning::planGrasps(object, planning::handModel(*robot, robot->arms().front())).grasps;
  if (grasps.size() > 16) grasps.resize(16);
  std::vector<std::set<std::string>> arms(spots.size());
  for (const auto& r : planning::reachableGrasps(world, object, grasps, spots, reach))
    arms[static_cast<std::size_t>(r.placement)].insert(r.arm);
  const planning::Placement* from = nullptr;
  for (std::size_t i = 0; i < spots.size() && !from; ++i)
    if (arms[i].count("right")) from = &spots[i];
  if (!from)
    throw geometry::InputError("--robot-at auto: the right hand reaches no free spot on the table for the object");
  const planning::Placement* to = nullptr;
  double best = 0;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const double d = (spots[i].T_world_object.translation() - from->T_world_object.translation()).head<2>().norm();
    if (!arms[i].empty() && d >= 0.15 && (!to || d < best)) to = &spots[i], best = d;
  }
  if (!to) throw geometry::InputError("--robot-at auto: no second free spot within reach 15 cm or more from the first");
  task.name = "demo: the box from one free spot of the table to another";
  task.initial_pose = from->T_world_object;
  task.target_pose = to->T_world_object;
  task.target.reset();
}

}  // namespace

PerceivedTask perceiveForTask(const perception::Dataset& dataset, planning::Task task, const std::string& robot_at,
                              const perception::PerceptionOptions& perception_options,
                              const perception::Progress& progress) {
  PerceivedTask out;
  out.robot = geometry::loadRobot(task.robot);
  perception::PerceptionOptions options = perception_options;
  options.robot_filter.robot = out.robot;
  out.cell = perception::perceive(dataset, options, progress);
  if (out.cell.scene.frame != "WAIST") {
    if (robot_at != "auto")
      throw geometry::InputError(dataset.source.string() +
                                 ": no camera pose in WAIST: give the calibration (--camera) or --robot-at auto");
    // The camera's pose is now the virtual robot's view of it: the recording is perceived again
    // as a posed one, so that all a posed recording gets holds here too (the robot's workspace,
    // the space no view observed made an obstacle). The recording holds no robot of ours: none
    // is filtered out of it.
    perception::Dataset posed = dataset;
    const geometry::Pose T_waist_camera = robotAtTable(out.cell.scene);
    for (perception::DepthFrame& f : posed.frames) f.camera_pose = T_waist_camera;
    options.robot_filter.robot = nullptr;
    out.cell = perception::perceive(posed, options, progress);
    out.cell.notes.insert(out.cell.notes.begin(),
                          "--robot-at auto: a virtual HiroNX stands at the largest table (no camera pose was "
                          "recorded); the recording was perceived again in its WAIST frame");
    out.robot_placed = true;
  }
  if (out.robot_placed && !task.target && !task.target_pose) {
    // A real recording has no box of ours in it: it is put on a free spot and moved to another.
    chooseDemoTask(out.cell.scene, out.robot, task);
  } else if (!out.robot_placed) {
    const planning::ObjectModel object = planning::loadObject(task.object_mesh, task.object);
    out.object_pieces = dropTheObject(out.cell.scene, object, task.initial_pose);
  }
  if (task.target) nameTargetSurface(out.cell.scene, *task.target);
  out.task = std::move(task);
  return out;
}

void nameTargetSurface(const geometry::Scene& scene, planning::PlacementTarget& target) {
  const auto under = [&](const geometry::SupportSurface& s) {
    return s.covers({target.point.x(), target.point.y(), s.height});
  };
  for (const auto& s : scene.support_surfaces)
    if (s.id == target.surface && under(s)) return;
  const geometry::SupportSurface* best = nullptr;
  for (const auto& s : scene.support_surfaces) {
    if (under(s) && (!best || s.height > best->height)) best = &s;
  }
  if (!best) {
    std::ostringstream msg;
    msg << "target (" << target.point.x() << ", " << target.point.y() << ") is on no perceived support surface";
    throw geometry::InputError(msg.str());
  }
  target.surface = best->id;
}

PlannedTask planTask(const planning::Task& task, geometry::Scene scene, std::uint64_t seed, double time_limit) {
  const auto start = std::chrono::steady_clock::now();
  PlannedTask out{planning::setUpTask(task, std::move(scene)), {}, 0.0};
  if (out.setup.problem.targets.empty()) {
    out.result.reason = "the target has no placement: " + out.setup.no_target_reason;
  } else {
    planning::ManipulationOptions options = planning::manipulationOptions(task);
    options.seed = seed;
    options.time_limit = time_limit;
    out.result = planning::planManipulation(out.setup.problem, options);
    planning::describeCell(out.setup, out.result.plan);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::optional<std::filesystem::path> writeGraph(const std::filesystem::path& dot, const std::string& graphviz) {
  geometry::writeFileAtomically(dot, graphviz);
  std::filesystem::path svg = dot;
  svg.replace_extension(".svg");
  std::error_code ec;
  std::filesystem::remove(svg, ec);
  const auto quoted = [](const std::filesystem::path& p) {
    std::string q = "'";
    for (const char c : p.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  if (std::system("command -v dot >/dev/null 2>&1") != 0) return std::nullopt;
  if (std::system(("dot -Tsvg " + quoted(dot) + " -o " + quoted(svg) + " 2>/dev/null").c_str()) != 0)
    return std::nullopt;
  return svg;
}

}  // namespace cellplan::cell

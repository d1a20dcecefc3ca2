#include "cell/cell_stages.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <set>
#include <sstream>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/robot_loader.h"
#include "task_objects.h"

namespace cellplan::cell {
namespace {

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

// The registered model set down on the surface it stands on: moved along the surface's normal
// until its lowest point is on the plane (a fit leaves it a few millimetres in or above).
geometry::Pose onSupport(const planning::ObjectModel& model, geometry::Pose T, const geometry::SupportSurface& s) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& v : model.hull.vertices) lowest = std::min(lowest, s.normal.dot(T * v) + s.offset);
  T.pretranslate(-lowest * s.normal);
  return T;
}

}  // namespace

PerceivedTask perceiveForTask(const perception::Dataset& dataset, planning::Task task, const TaskObject& object,
                              const perception::PerceptionOptions& options, const perception::Progress& progress) {
  PerceivedTask out = perceiveCell(dataset, task, object, options, progress);
  setUpTaskObject(out, std::move(task), object);
  return out;
}

PerceivedTask perceiveCell(const perception::Dataset& dataset, const planning::Task& task, const TaskObject& object,
                           const perception::PerceptionOptions& perception_options,
                           const perception::Progress& progress) {
  PerceivedTask out;
  out.robot = geometry::loadRobot(task.robot);
  perception::PerceptionOptions options = perception_options;
  options.robot_filter.robot = out.robot;
  out.cell = perception::perceive(dataset, options, progress);
  if (out.cell.scene.frame != "WAIST") {
    if (object.robot_at != "auto")
      throw geometry::InputError(dataset.source.string() +
                                 ": no camera pose in WAIST: give the calibration (--camera) or --robot-at auto");
    // The camera's pose is now the virtual robot's view of it: the recording is perceived again
    // as a posed one, so that all a posed recording gets holds here too (the robot's workspace,
    // the space no view observed made an obstacle). The recording holds no robot of ours: its
    // readings are kept, and the space the virtual robot fills is not unknown (robot_filter.h).
    perception::Dataset posed = dataset;
    const geometry::Pose T_waist_camera = robotAtTable(out.cell.scene);
    for (perception::DepthFrame& f : posed.frames) f.camera_pose = T_waist_camera;
    options.robot_filter.virtual_robot = true;
    out.cell = perception::perceive(posed, options, progress);
    out.cell.notes.insert(out.cell.notes.begin(),
                          "--robot-at auto: a virtual HiroNX stands at the largest table (the recording has no "
                          "camera pose); the recording was perceived again in its WAIST frame");
    out.robot_placed = true;
  }
  return out;
}

void setUpTaskObject(PerceivedTask& out, planning::Task task, const TaskObject& object) {
  if (out.robot_placed && !object.target_given) task.target.reset(), task.target_pose.reset();
  geometry::Scene& scene = out.cell.scene;
  if (!object.perceived.empty()) {
    // A perceived object: it starts where it was seen, with the mass given or assumed.
    task.object.mass = object.mass.value_or(kAssumedObjectMass);
    const ChosenObject chosen = chooseObject(scene, out.robot, object.perceived, task.object);
    const geometry::PerceivedObject seen = *chosen.object;  // the scene changes below
    planning::ObjectModel model = objectModelOf(seen, task.object);
    out.object = {seen.id, "perceived", *task.object.mass, !object.mass.has_value()};
    task.name = "perceived " + seen.id + " (" + std::to_string(chosen.reachable) + " grasps reached)";
    out.object_pieces = dropTheObject(scene, model, seen.pose);
    task.initial_pose = seen.pose;
    out.object_mesh = seen.mesh_file;
    task.object_mesh.clear();  // the cell's file, once written (PerceivedTask::object_mesh)
    if (!object.model.empty()) {
      planning::ObjectOptions options = task.object;
      options.scale = object.model_scale;
      model = planning::loadObject(object.model, options);
      out.fit = perception::registerModel(*model.mesh, out.cell.cloud, seen, out.cell.occupancy.get());
      if (!out.fit->accepted) throw TaskNotPossible("--object-mesh " + object.model.string() + ": " + out.fit->why);
      task.object_mesh = object.model, task.object.scale = object.model_scale;
      task.initial_pose = onSupport(model, out.fit->T_scene_model, scene.surface(seen.support));
      task.name += ", its model " + object.model.filename().string() + " registered";
      out.object_mesh.clear();
      out.object_pieces += dropTheObject(scene, model, task.initial_pose);
    }
    if (!task.target && !task.target_pose && object.demo_target)
      task.target_pose = SpotChooser(scene, out.robot, model).target(task.initial_pose);
  } else if (out.robot_placed) {
    // A real recording has no box of ours in it: it is put on a free spot and moved to another.
    const planning::ObjectModel model = planning::loadObject(task.object_mesh, task.object);
    const SpotChooser spots(scene, out.robot, model);
    task.initial_pose = spots.start();
    if (!task.target && !task.target_pose && object.demo_target) task.target_pose = spots.target(task.initial_pose);
    task.name = "demonstration: the task's " + model.name + " put on a free spot of the table";
    out.object = {model.name, "virtual", model.mass.mass, !task.object.mass.has_value()};
  } else {
    const planning::ObjectModel model = planning::loadObject(task.object_mesh, task.object);
    out.object_pieces = dropTheObject(scene, model, task.initial_pose);
    out.object = {model.name, "task", model.mass.mass, !task.object.mass.has_value()};
  }
  if (task.target) nameTargetSurface(scene, *task.target);
  out.task = std::move(task);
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

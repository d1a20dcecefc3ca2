#include "task_check_command.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "geometry/scene.h"
#include "planning/grasp_reachability.h"
#include "planning/stable_poses.h"
#include "planning/task_planner.h"

namespace cellplan::app {
namespace {

using nlohmann::json;

// How far the start may be from resting exactly: its down direction from a stable pose's face
// normal, its lowest point from the surface (a task file's poses are rounded to 0.1 mm).
constexpr double kRestAngle = 0.05;    // rad
constexpr double kRestGap = 0.002;     // m
constexpr double kClearLift = 0.0011;  // m the object is lifted to be checked clear of its support

struct TaskCheckInput {
  std::string task;
  bool json = false;
};

// Where the object is at its start: on which surface, in which stable pose, clear of the cell.
struct StartRest {
  std::optional<std::string> surface;
  std::optional<int> stable_pose;
  bool clear = false;
};

// What each arm reaches: grasps at the start, candidate placements of the target.
using ArmCounts = std::map<std::string, int>;

struct TaskCheck {
  std::string task;
  int grasps = 0;
  StartRest start;
  ArmCounts start_arms, target_arms;
  int targets = 0;
  std::string no_target_reason;
  std::vector<std::string> problems;  // empty: both sides reachable
};

StartRest startRest(const planning::TaskSetup& setup, const geometry::Scene& scene) {
  StartRest rest;
  const geometry::Pose& T = setup.problem.initial.T_world_object;
  const Eigen::Vector3d down = T.linear().transpose() * -scene.up;
  for (const planning::StablePose& pose : planning::stablePoses(setup.object))
    if (std::acos(std::clamp(pose.face_normal.dot(down), -1.0, 1.0)) <= kRestAngle) rest.stable_pose = pose.id;
  const Eigen::Vector3d com = T * setup.object.mass.center_of_mass;
  for (const geometry::SupportSurface& s : scene.support_surfaces) {
    double gap = 1e9;
    for (const Eigen::Vector3d& v : setup.object.hull.vertices) gap = std::min(gap, s.normal.dot(T * v) + s.offset);
    if (std::abs(gap) <= kRestGap && s.covers(com)) rest.surface = s.id;
  }
  geometry::Pose lifted = T;
  lifted.translation() += kClearLift * scene.up;
  const geometry::MovableObject probe{
      setup.object.name, planning::hullGeometry(setup.object), std::nullopt, lifted, {}, true};
  rest.clear = !geometry::collidesWithEnvironment(*setup.world, probe);
  return rest;
}

// Per arm, how many distinct grasps (at one placement) or placements (over several) it reaches.
ArmCounts reachingArms(const planning::TaskSetup& setup, const std::vector<planning::Placement>& places,
                       bool by_placement) {
  ArmCounts counts;
  for (const auto& arm : setup.world->robot().arms()) counts[arm.name] = 0;
  std::map<std::string, std::set<int>> seen;
  for (const auto& r : planning::reachableGrasps(*setup.world, setup.object, setup.problem.grasps, places))
    seen[r.arm].insert(by_placement ? r.placement : r.grasp);
  for (const auto& [arm, ids] : seen) counts[arm] = static_cast<int>(ids.size());
  return counts;
}

std::set<std::string> armsOf(const ArmCounts& counts) {
  std::set<std::string> arms;
  for (const auto& [arm, n] : counts)
    if (n > 0) arms.insert(arm);
  return arms;
}

TaskCheck checkTask(const planning::Task& task) {
  const geometry::Scene scene = geometry::readScene(task.scene);
  const planning::TaskSetup setup = planning::setUpTask(task, scene);
  TaskCheck c;
  c.task = task.name;
  c.grasps = static_cast<int>(setup.problem.grasps.size());
  c.start = startRest(setup, scene);
  if (!c.start.surface)
    c.problems.push_back("the object at its start rests on no support surface");
  else if (!c.start.stable_pose)
    c.problems.push_back("the object at its start is not in a stable pose");
  if (!c.start.clear) c.problems.push_back("the object at its start collides with the cell");
  c.start_arms = reachingArms(setup, {setup.problem.initial}, false);
  if (armsOf(c.start_arms).empty()) c.problems.push_back("no arm reaches the object at its start");
  c.targets = static_cast<int>(setup.problem.targets.size());
  c.no_target_reason = setup.no_target_reason;
  if (c.targets == 0) {
    c.problems.push_back("the target has no placement: " + setup.no_target_reason);
  } else {
    c.target_arms = reachingArms(setup, setup.problem.targets, true);  // their ids are distinct
    if (armsOf(c.target_arms).empty())
      c.problems.push_back("no arm reaches the object at any of the " + std::to_string(c.targets) +
                           " target placements");
  }
  return c;
}

// Neither arm reaches both ends: the object must change hands (hand-over or put down and re-grasp).
bool needsChangeOfHands(const TaskCheck& c) {
  const std::set<std::string> start = armsOf(c.start_arms), target = armsOf(c.target_arms);
  if (start.empty() || target.empty()) return false;
  for (const std::string& arm : start)
    if (target.count(arm)) return false;
  return true;
}

std::string counts(const ArmCounts& arms, const char* unit) {
  std::ostringstream out;
  const char* sep = "";
  for (const auto& [arm, n] : arms) out << sep << arm << " " << n << " " << unit, sep = ", ";
  return out.str();
}

void printText(const TaskCheck& c) {
  std::cout << "task " << c.task << ": " << c.grasps << " grasps\n";
  std::cout << "start: "
            << (c.start.surface ? "rests on '" + *c.start.surface + "'" : std::string("rests on no surface"));
  if (c.start.stable_pose) std::cout << " in stable pose " << *c.start.stable_pose;
  std::cout << ", " << (c.start.clear ? "clear of the cell" : "in collision with the cell") << "; reached by "
            << counts(c.start_arms, "grasp(s)") << "\n";
  if (c.targets == 0)
    std::cout << "target: no placement (" << c.no_target_reason << ")\n";
  else
    std::cout << "target: " << c.targets << " candidate placements; reached by " << counts(c.target_arms, "of them")
              << "\n";
  if (c.problems.empty()) {
    std::cout << "reachable: start and target"
              << (needsChangeOfHands(c) ? " (by different arms: a change of hands)" : "") << "\n";
  }
  for (const std::string& p : c.problems) std::cout << "not reachable: " << p << "\n";
}

void printJson(const TaskCheck& c) {
  json start = {{"surface", c.start.surface ? json(*c.start.surface) : json(nullptr)},
                {"stable_pose", c.start.stable_pose ? json(*c.start.stable_pose) : json(nullptr)},
                {"clear", c.start.clear},
                {"arms", c.start_arms}};
  json target = {{"candidates", c.targets}, {"arms", c.target_arms}};
  if (c.targets == 0) target["no_target_reason"] = c.no_target_reason;
  const json out = {{"task", c.task},
                    {"grasps", c.grasps},
                    {"start", start},
                    {"target", target},
                    {"reachable", c.problems.empty()},
                    {"change_of_hands", needsChangeOfHands(c)},
                    {"problems", c.problems}};
  std::cout << out.dump(1) << "\n";
}

int check(const TaskCheckInput& in) {
  const TaskCheck c = checkTask(planning::readTask(in.task));
  in.json ? printJson(c) : printText(c);
  return c.problems.empty() ? 0 : 1;
}

}  // namespace

void addTaskCommands(CLI::App& app, int& exit_code) {
  CLI::App* task = app.add_subcommand("task", "Inspect a task (task.json)");
  task->require_subcommand(1);
  auto in = std::make_shared<TaskCheckInput>();
  CLI::App* cmd = task->add_subcommand(
      "check",
      "Whether the object rests clear at its start and which arms reach it there and at the target's candidate "
      "placements (exit 0: some arm reaches each, 1: not, with the reason)");
  cmd->add_option("task", in->task, "task.json")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", in->json, "print the answer as JSON");
  cmd->callback([in, &exit_code] { exit_code = check(*in); });
}

}  // namespace cellplan::app

#include "task_check.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "geometry/arm_ik.h"
#include "geometry/scene.h"
#include "planning/grasp_reachability.h"
#include "planning/stable_poses.h"
#include "planning/task_planner.h"

namespace cellplan::app {
namespace {

// How far the start may be from resting exactly: its down direction from a stable pose's face
// normal, its lowest point from the surface.
constexpr double kRestAngle = 0.05;    // rad
constexpr double kRestGap = 0.002;     // m
constexpr double kClearLift = 0.0011;  // m the object is raised to be checked clear of its support
constexpr double kLift = 0.03;         // m a hand lifts the object off its support (the planner's lift)

// Where plans start and end: the robot's default configuration, as the task set-up takes it.
Eigen::VectorXd home(const planning::TaskSetup& setup) { return setup.world->robot().defaultConfiguration(); }

// The object resting at T (touching its support), clear of the robot at home.
bool clearOfRobot(const planning::TaskSetup& setup, const geometry::Pose& T, geometry::CollisionData& data) {
  const geometry::MovableObject resting{
      setup.object->name, planning::collisionGeometry(*setup.object), std::nullopt, T, {}, false};
  return !geometry::checkCollision(*setup.world, data, home(setup), {resting}).collision;
}

StartRest startRest(const planning::TaskSetup& setup, const geometry::Scene& scene, geometry::CollisionData& data) {
  StartRest rest;
  const geometry::Pose& T = setup.problem.initial.T_world_object;
  const Eigen::Vector3d down = T.linear().transpose() * -scene.up;
  for (const planning::StablePose& pose : planning::stablePoses(*setup.object))
    if (std::acos(std::clamp(pose.face_normal.dot(down), -1.0, 1.0)) <= kRestAngle) rest.stable_pose = pose.id;
  const Eigen::Vector3d com = T * setup.object->mass.center_of_mass;
  for (const geometry::SupportSurface& s : scene.support_surfaces) {
    double gap = 1e9;
    for (const Eigen::Vector3d& v : setup.object->hull.vertices) gap = std::min(gap, s.normal.dot(T * v) + s.offset);
    if (std::abs(gap) <= kRestGap && s.covers(com)) rest.surface = s.id;
  }
  geometry::Pose raised = T;
  raised.translation() += kClearLift * scene.up;
  const geometry::MovableObject probe{
      setup.object->name, planning::hullGeometry(*setup.object), std::nullopt, raised, {}, true};
  rest.clear_of_cell = !geometry::collidesWithEnvironment(*setup.world, probe);
  rest.clear_of_robot = clearOfRobot(setup, T, data);
  return rest;
}

// Whether the arm at a reachable grasp also lifts the object kLift straight off its support (IK
// nearest the grasp, free of the cell with the object in the hand): taking an object and putting
// it down need that.
bool liftsOff(const planning::TaskSetup& setup, const planning::ReachableGrasp& r, const planning::Placement& place,
              const planning::Grasp& grasp, geometry::CollisionData& data) {
  const geometry::RobotModel& robot = setup.world->robot();
  const geometry::ArmIkSolver solver(robot, r.arm);
  const geometry::Pose T_object_tcp = r.flipped ? grasp.flippedTcp() : grasp.T_object_tcp;
  geometry::Pose T = place.T_world_object * T_object_tcp;
  T.translation().z() += kLift;
  const auto solutions = solver.solve(T, {r.q_grasp}).solutions;
  const auto nearest = std::min_element(solutions.begin(), solutions.end(), [&](const auto& a, const auto& b) {
    return (a - r.q_grasp).squaredNorm() < (b - r.q_grasp).squaredNorm();
  });
  if (nearest == solutions.end()) return false;
  Eigen::VectorXd q = *nearest;
  for (int v : robot.groups()[*solver.arm().hand].variables) q[v] = r.q_grasp[v];
  const planning::HandModel hand = planning::handModel(robot, solver.arm());
  geometry::MovableObject held =
      planning::heldObject(*setup.object, planning::collisionGeometry(*setup.object), hand, T_object_tcp);
  held.check_environment = true;
  return !geometry::checkCollision(*setup.world, data, q, {held}).collision;
}

// Per arm, how many distinct grasps (at one place) or places (of several) it reaches.
ArmCounts reachingArms(const planning::TaskSetup& setup, const std::vector<planning::Placement>& places, bool by_place,
                       geometry::CollisionData& data) {
  ArmCounts counts;
  for (const auto& arm : setup.world->robot().arms()) counts[arm.name] = 0;
  std::map<int, const planning::Grasp*> grasps;
  for (const planning::Grasp& g : setup.problem.grasps) grasps[g.id] = &g;
  std::map<int, const planning::Placement*> by_id;
  for (const planning::Placement& p : places) by_id[p.id] = &p;
  std::map<std::string, std::set<int>> seen;
  for (const auto& r : planning::reachableGrasps(*setup.world, *setup.object, setup.problem.grasps, places))
    if (liftsOff(setup, r, *by_id.at(r.placement), *grasps.at(r.grasp), data))
      seen[r.arm].insert(by_place ? r.placement : r.grasp);
  for (const auto& [arm, ids] : seen) counts[arm] = static_cast<int>(ids.size());
  return counts;
}

std::set<std::string> armsOf(const ArmCounts& counts) {
  std::set<std::string> arms;
  for (const auto& [arm, n] : counts)
    if (n > 0) arms.insert(arm);
  return arms;
}

void checkStart(const planning::TaskSetup& setup, const geometry::Scene& scene, geometry::CollisionData& data,
                TaskCheck& c) {
  c.start = startRest(setup, scene, data);
  if (!c.start.surface)
    c.problems.push_back("the object at its start rests on no support surface");
  else if (!c.start.stable_pose)
    c.problems.push_back("the object at its start is not in a stable pose");
  if (!c.start.clear_of_cell) c.problems.push_back("the object at its start collides with the cell");
  if (!c.start.clear_of_robot) c.problems.push_back("the object at its start collides with the robot at home");
  c.start_arms = reachingArms(setup, {setup.problem.initial}, false, data);
  if (armsOf(c.start_arms).empty()) c.problems.push_back("no arm reaches the object at its start");
}

void checkTarget(const planning::TaskSetup& setup, geometry::CollisionData& data, TaskCheck& c) {
  c.targets = static_cast<int>(setup.problem.targets.size());
  c.no_target_reason = setup.no_target_reason;
  if (c.targets == 0) {
    c.problems.push_back("the target has no placement: " + setup.no_target_reason);
    return;
  }
  std::vector<planning::Placement> clear;  // a plan ends with the robot back home, the object left there
  for (const planning::Placement& p : setup.problem.targets)
    if (clearOfRobot(setup, p.T_world_object, data)) clear.push_back(p);
  c.targets_clear = static_cast<int>(clear.size());
  const std::string of = " of the " + std::to_string(c.targets) + " target placements";
  if (clear.empty()) {
    c.problems.push_back("the object at each" + of + " collides with the robot at home");
    return;
  }
  c.target_arms = reachingArms(setup, clear, true, data);  // their ids are distinct
  if (armsOf(c.target_arms).empty()) c.problems.push_back("no arm reaches the object at any" + of);
}

}  // namespace

bool TaskCheck::needsChangeOfHands() const {
  const std::set<std::string> at_start = armsOf(start_arms), at_target = armsOf(target_arms);
  if (at_start.empty() || at_target.empty()) return false;
  return std::none_of(at_start.begin(), at_start.end(), [&](const std::string& arm) { return at_target.count(arm); });
}

TaskCheck checkTask(const planning::Task& task) {
  const geometry::Scene scene = geometry::readScene(task.scene);
  const planning::TaskSetup setup = planning::setUpTask(task, scene);
  geometry::CollisionData data(*setup.world);
  TaskCheck c;
  c.task = task.name;
  c.grasps = static_cast<int>(setup.problem.grasps.size());
  const geometry::CollisionResult at_home = geometry::checkCollision(*setup.world, data, home(setup), {});
  c.home_clear = !at_home.collision;
  if (!c.home_clear) {
    const std::string pair =
        at_home.pairs.empty() ? "" : " (" + at_home.pairs[0].body_a + " <-> " + at_home.pairs[0].body_b + ")";
    c.problems.push_back("the robot at home collides with the cell" + pair);
  }
  checkStart(setup, scene, data, c);
  checkTarget(setup, data, c);
  return c;
}

}  // namespace cellplan::app

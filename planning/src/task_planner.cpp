#include "planning/task_planner.h"

#include <algorithm>
#include <chrono>
#include <tuple>

#include "geometry/kinematics.h"
#include "geometry/robot_loader.h"
#include "planning/stable_poses.h"

namespace cellplan::planning {
namespace {

// The target's candidates in the order they are tried: the first of each yaw, spread over the
// turn (0, 180, 90, 270 deg...), for every stable pose, most stable first, before the next yaw;
// ties by position. Only geometry decides the order.
std::vector<Placement> orderTargets(std::vector<Placement> targets) {
  const auto yawRank = [](double yaw) {
    const int k = static_cast<int>(std::lround(yaw / (M_PI / 4))) & 7;  // eighths of a turn
    static const int reversed[8] = {0, 4, 2, 6, 1, 5, 3, 7};
    return reversed[k];
  };
  std::stable_sort(targets.begin(), targets.end(), [&](const Placement& a, const Placement& b) {
    const auto ka = std::tuple{yawRank(a.yaw), a.stable_pose, a.T_world_object.translation().x(),
                               a.T_world_object.translation().y()};
    const auto kb = std::tuple{yawRank(b.yaw), b.stable_pose, b.T_world_object.translation().x(),
                               b.T_world_object.translation().y()};
    return ka < kb;
  });
  return targets;
}

// Draws intermediate places on every surface of the cell. It keeps its own copies of the scene
// and the object, so that the problem's sampler outlives the set-up it came from.
struct PlaceSampler {
  PlaceSampler(geometry::Scene s, ObjectModel o, const geometry::CollisionWorld& world)
      : scene(std::move(s)), object(std::move(o)), planner(object, stablePoses(object), scene, world) {}
  geometry::Scene scene;
  ObjectModel object;
  PlacementPlanner planner;
};

// The space in front of the chest that both hands share, where hand-over poses are drawn: ahead of
// the shoulders, between them, from above the largest surface up to shoulder height.
std::optional<Eigen::AlignedBox3d> handoverRegion(const geometry::RobotModel& robot, const Eigen::VectorXd& home,
                                                  const geometry::Scene& scene, double clearance) {
  if (robot.arms().size() < 2) return std::nullopt;
  geometry::KinematicsData kin(robot);
  geometry::forwardKinematics(robot, home, kin);
  Eigen::AlignedBox3d shoulders;
  for (const auto& arm : robot.arms()) {
    const geometry::Joint& j0 = robot.joint(robot.armGroup(arm).joints.front());
    shoulders.extend((kin.linkPose(j0.parent) * j0.T_parent_joint).translation());
  }
  const double reach_ahead = shoulders.sizes().y();  // as far ahead as the shoulders are apart, and as far again
  double floor = shoulders.min().z() - 2 * reach_ahead;
  if (const geometry::SupportSurface* largest = scene.largestSurface()) floor = largest->height + clearance;
  Eigen::AlignedBox3d box(
      Eigen::Vector3d(shoulders.max().x() + 0.5 * reach_ahead, shoulders.min().y(), floor),
      Eigen::Vector3d(shoulders.max().x() + 2.0 * reach_ahead, shoulders.max().y(), shoulders.min().z()));
  if (box.isEmpty()) return std::nullopt;
  return box;
}

}  // namespace

ManipulationOptions manipulationOptions(const Task& task) {
  ManipulationOptions o;
  o.seed = task.options.seed;
  o.time_limit = task.options.time_limit;
  o.styles = task.options.styles;
  return o;
}

TaskSetup setUpTask(const Task& task, const TaskSetupOptions& o) {
  return setUpTask(task, geometry::readScene(task.scene), o);
}

TaskSetup setUpTask(const Task& task, geometry::Scene scene, const TaskSetupOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  TaskSetup s{task,
              geometry::loadRobot(task.robot),
              std::move(scene),
              nullptr,
              std::make_shared<const ObjectModel>(loadObject(task.object_mesh, task.object)),
              {},
              {},
              0.0};
  s.world = std::make_unique<geometry::CollisionWorld>(s.robot, geometry::environmentOf(s.scene));
  const PlacementPlanner placements(*s.object, stablePoses(*s.object), s.scene, *s.world);
  ManipulationProblem& p = s.problem;
  p.world = s.world.get();
  p.object = s.object.get();
  const HandModel hand = handModel(*s.robot, s.robot->arms().front());
  const GraspRequest one_hand;
  p.grasps = planGrasps(*s.object, hand, one_hand).grasps;
  p.hands = handsFor(task.options.hands, s.object->mass.mass, s.robot->description().payload);
  if (p.hands.hands != Hands::kOne && !p.hands.too_heavy && s.robot->arms().size() >= 2)
    p.grasp_pairs = addGraspPairs(*s.object, hand, one_hand, graspPairRequest(*s.robot, *s.object), p.grasps);
  p.home = s.robot->defaultConfiguration();
  p.initial = {0, "", 0, 0.0, task.initial_pose};

  if (task.target_pose) {
    p.targets.push_back({0, "", 0, 0.0, *task.target_pose});
  } else {
    // Every candidate, best first: the planner evaluates them lazily, a batch at a time.
    p.targets = orderTargets(placements.forTarget(*task.target));
    if (p.targets.empty()) s.no_target_reason = placements.whyNot(*task.target);
  }
  for (std::size_t i = 0; i < p.targets.size(); ++i) p.targets[i].id = static_cast<int>(i);

  // Intermediate places and hand-over poses are drawn by the planner as it needs them.
  auto sampler = std::make_shared<PlaceSampler>(s.scene, *s.object, *s.world);
  PlacementRequest request;
  p.sample_place = [sampler, request](std::mt19937_64& rng) { return sampler->planner.sample(rng, request); };
  p.handover_region = handoverRegion(*s.robot, p.home, s.scene, o.handover_clearance);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

void describeCell(const TaskSetup& setup, Plan& plan) {
  plan.scene = setup.scene.source;
  plan.object = Plan::Object{setup.task.object_mesh, setup.task.object.scale, setup.task.initial_pose};
}

}  // namespace cellplan::planning

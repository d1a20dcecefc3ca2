#include "planning/task_planner.h"

#include <algorithm>
#include <chrono>
#include <set>

#include "geometry/robot_loader.h"
#include "planning/grasp_reachability.h"
#include "planning/stable_poses.h"

namespace cellplan::planning {
namespace {

// Every k-th of the list, so that what is kept spreads over it (yaws, positions).
template <typename T>
std::vector<T> spread(const std::vector<T>& all, std::size_t n) {
  if (all.size() <= n) return all;
  std::vector<T> out;
  const double step = static_cast<double>(all.size()) / static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) out.push_back(all[static_cast<std::size_t>(k * step)]);
  return out;
}

}  // namespace

TaskSetup setUpTask(const Task& task, const TaskSetupOptions& o) { return setUpTask(task, geometry::readScene(task.scene), o); }

TaskSetup setUpTask(const Task& task, geometry::Scene scene, const TaskSetupOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  TaskSetup s{task, geometry::loadRobot(task.robot), std::move(scene), nullptr, loadObject(task.object_mesh, task.object), {}, {}, 0.0};
  s.world = std::make_unique<geometry::CollisionWorld>(s.robot, geometry::environmentOf(s.scene));
  const PlacementPlanner placements(s.object, stablePoses(s.object), s.scene, *s.world);
  ManipulationProblem& p = s.problem;
  p.world = s.world.get();
  p.object = &s.object;
  p.grasps = planGrasps(s.object, handModel(*s.robot, s.robot->arms().front())).grasps;
  p.home = s.robot->defaultConfiguration();
  p.initial = {0, "", 0, 0.0, task.initial_pose};

  if (task.target_pose) {
    p.targets.push_back({0, "", 0, 0.0, *task.target_pose});
  } else {
    std::vector<Placement> targets = placements.forTarget(*task.target);
    if (targets.empty()) s.no_target_reason = placements.whyNot(*task.target);
    p.targets = spread(targets, o.max_targets);
  }

  // Intermediate places: candidates spread over every surface, kept where both arms reach the
  // object with some grasp (only there can a put-down change the hand).
  PlacementRequest coarse;
  coarse.spacing = o.intermediate_spacing;
  coarse.yaw_samples = 4;
  std::vector<Placement> candidates = placements.everywhere(coarse);
  for (std::size_t i = 0; i < candidates.size(); ++i) candidates[i].id = static_cast<int>(i);
  GraspReachRequest reach;
  reach.seed = p.home;
  const std::vector<Grasp> probe = spread(p.grasps, 8);
  std::vector<std::set<std::string>> arms(candidates.size());
  for (const ReachableGrasp& r : reachableGrasps(*s.world, s.object, probe, candidates, reach))
    arms[static_cast<std::size_t>(r.placement)].insert(r.arm);
  std::vector<Placement> both;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (arms[i].size() == s.robot->arms().size()) both.push_back(candidates[i]);
  p.intermediates = spread(both, o.max_intermediates);

  // Hand-overs in front of the chest, above the largest surface, in four orientations.
  if (const geometry::SupportSurface* largest = s.scene.largestSurface()) {
    // Between the arms (y = 0), as near the robot as the surface allows: where both reach.
    double near_x = 1e9;
    for (const auto& v : largest->polygon) near_x = std::min(near_x, v.x());
    const Eigen::Vector3d at(std::max(near_x + 0.15, 0.3), 0.0, largest->height + o.air_height);
    for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(M_PI / 2, 0, 0), Eigen::Vector3d(0, M_PI / 2, 0),
                                       Eigen::Vector3d(0, 0, M_PI / 2)})
      p.air.push_back(geometry::poseFromXyzRpy(at, rpy));
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

void describeCell(const TaskSetup& setup, Plan& plan) {
  plan.scene = setup.scene.source;
  plan.object = Plan::Object{setup.task.object_mesh, setup.task.object.scale, setup.task.initial_pose};
}

}  // namespace cellplan::planning

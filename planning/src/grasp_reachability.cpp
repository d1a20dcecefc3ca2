#include "planning/grasp_reachability.h"

#include <algorithm>
#include <cmath>

#include "geometry/arm_ik.h"

namespace cellplan::planning {

using geometry::Pose;

geometry::MovableObject heldObject(const ObjectModel& object, const geometry::CollisionGeometry& geometry,
                                   const HandModel& hand, const Pose& T_object_tcp) {
  // Resting on its placement it touches the support: the placement planner checked it there.
  return {object.name, geometry, hand.arm->tcp, T_object_tcp.inverse(), hand.links, false};
}

namespace {

void setOpening(const geometry::RobotModel& robot, const geometry::Arm& arm, double opening, Eigen::VectorXd& q) {
  for (int v : robot.groups()[*arm.hand].variables)
    q[v] = std::clamp(0.5 * opening, robot.lowerLimits()[v], robot.upperLimits()[v]);
}

// Chest angles that face the object: the chest's front turned to it, and half way (the arm's own
// reach does the rest), within the joint's limits; the seed's own angle left out.
std::vector<double> chestTowards(const geometry::RobotModel& robot, const geometry::Arm& arm, const Eigen::Vector3d& p,
                                 const Eigen::VectorXd& seed) {
  const int v = arm.base_variables.front();
  const double facing = std::atan2(p.y(), p.x());
  std::vector<double> out;
  for (double a : {facing, 0.5 * facing}) {
    const double clamped = std::clamp(a, robot.lowerLimits()[v], robot.upperLimits()[v]);
    if (std::abs(clamped - seed[v]) > 0.05) out.push_back(clamped);
  }
  return out;
}

}  // namespace

std::vector<ReachableGrasp> reachableGrasps(const geometry::CollisionWorld& world, const ObjectModel& object,
                                            const std::vector<Grasp>& grasps, const std::vector<Placement>& placements,
                                            const GraspReachRequest& request) {
  const geometry::RobotModel& robot = world.robot();
  std::vector<std::string> arms = request.arms;
  if (arms.empty()) {
    for (const auto& a : robot.arms()) arms.push_back(a.name);
  }
  const Eigen::VectorXd seed = request.seed.size() ? request.seed : robot.defaultConfiguration();
  const geometry::CollisionGeometry geometry = collisionGeometry(object);
  geometry::CollisionData data(world);
  std::vector<ReachableGrasp> out;
  for (const auto& arm_name : arms) {
    const geometry::ArmIkSolver solver(robot, arm_name);
    const geometry::Arm& arm = solver.arm();
    const HandModel hand = handModel(robot, arm);
    for (const auto& placement : placements) {
      // Resting where it was placed, the object is an obstacle for the approaching hand.
      const geometry::MovableObject resting{object.name, geometry, std::nullopt, placement.T_world_object, {}, false};
      const auto tryGrasps = [&](const Eigen::VectorXd& from) {
        std::size_t found = 0;
        for (const auto& grasp : grasps) {
          for (bool flipped : {false, true}) {
            const Pose T_object_tcp = flipped ? grasp.flippedTcp() : grasp.T_object_tcp;
            const Pose T_world_tcp = placement.T_world_object * T_object_tcp;
            for (Eigen::VectorXd q : solver.solve(T_world_tcp, {from}).solutions) {
              setOpening(robot, arm, grasp.width, q);
              if (checkCollision(world, data, q, {heldObject(object, geometry, hand, T_object_tcp)}).collision)
                continue;
              Pose T_pre = T_world_tcp;
              T_pre.translation() -= grasp.pre_grasp_offset * T_world_tcp.linear().col(2);
              // The pre-grasp solution nearest the grasp one: the approach is then a short straight move.
              const auto pre = solver.solve(T_pre, {q}).solutions;
              const auto nearest = std::min_element(pre.begin(), pre.end(), [&](const auto& a, const auto& b) {
                return (a - q).squaredNorm() < (b - q).squaredNorm();
              });
              if (nearest == pre.end()) continue;
              Eigen::VectorXd q_pre = *nearest;
              setOpening(robot, arm, grasp.width + 2.0 * request.clearance, q_pre);
              if (checkCollision(world, data, q_pre, {resting}).collision) continue;
              out.push_back({grasp.id, flipped, placement.id, arm_name, q, q_pre});
              ++found;
              break;  // one configuration per (grasp, flip, placement, arm) is enough to know it is reachable
            }
          }
        }
        return found;
      };
      if (tryGrasps(seed) > 0 || !request.turn_chest || arm.base_variables.empty()) continue;
      // Out of this arm's reach with the chest as it is: the chest turned toward the object.
      for (double chest : chestTowards(robot, arm, placement.T_world_object.translation(), seed)) {
        Eigen::VectorXd turned = seed;
        turned[arm.base_variables.front()] = chest;
        if (tryGrasps(turned) > 0) break;
      }
    }
  }
  return out;
}

}  // namespace cellplan::planning

#pragma once
// Plans built by hand (IK on the HiroNX model) until the manipulation planner writes them.

#include <stdexcept>

#include "geometry/arm_ik.h"
#include "geometry/scene.h"
#include "planning/plan.h"
#include "planning/reachability.h"

namespace cellplan::test {

// The right hand picks an object at (0.30, -0.25) on a table 0.20 m below WAIST and puts it
// down at (0.30, -0.10): transit, approach, grasp, retreat, transfer, approach, release, retreat.
// place_dz: how much higher (or, negative, lower) than it was picked the box is put down.
inline planning::Plan rightPickAndPlace(const geometry::RobotModel& robot, double place_dz = 0.0) {
  const geometry::ArmIkSolver solver(robot, "right");
  const int hand = robot.groupNamed("rhand").variables.front();
  auto at = [&](const Eigen::Vector3d& p, const Eigen::VectorXd& seed) {
    const auto r = solver.solve(planning::topDownGrasp(p, 0.0), {seed});
    if (!r.solved()) throw std::runtime_error("test plan: " + r.reason);
    Eigen::VectorXd q = r.solutions.front();
    q[hand] = seed[hand];
    return q;
  };
  const double z = -0.20 + 0.05;  // grasp height: TCP 5 cm above the table
  Eigen::VectorXd q = robot.namedPose("initial");
  q[hand] = 0.04;  // open, 80 mm
  const Eigen::VectorXd start = q;
  const Eigen::VectorXd above_pick = at({0.30, -0.25, z + 0.08}, q);
  const Eigen::VectorXd pick = at({0.30, -0.25, z}, above_pick);
  Eigen::VectorXd picked = pick;
  picked[hand] = 0.025;  // closed on a 50 mm object
  const Eigen::VectorXd lifted = at({0.30, -0.25, z + 0.08}, picked);
  const Eigen::VectorXd above_place = at({0.30, -0.10, z + 0.08}, lifted);
  const Eigen::VectorXd place = at({0.30, -0.10, z + place_dz}, above_place);
  Eigen::VectorXd released = place;
  released[hand] = 0.04;
  const Eigen::VectorXd away = at({0.30, -0.10, z + 0.08}, released);
  using planning::StepKind;
  planning::Plan plan;
  plan.style = "right";
  plan.steps = {
      {StepKind::kTransit, "right", std::nullopt, std::nullopt, {start, 0.5 * (start + above_pick), above_pick}},
      {StepKind::kApproach, "right", 0, 0, {above_pick, pick}},
      {StepKind::kGrasp, "right", 0, 0, {pick, picked}},
      {StepKind::kRetreat, "right", 0, std::nullopt, {picked, lifted}},
      {StepKind::kTransfer, "right", 0, std::nullopt, {lifted, above_place}},
      {StepKind::kApproach, "right", 0, 1, {above_place, place}},
      {StepKind::kRelease, "right", 0, 1, {place, released}},
      {StepKind::kRetreat, "right", std::nullopt, 1, {released, away}}};
  return plan;
}

// A horizontal support surface at height z over x in [0.15, 0.75], y in [-0.6, 0.6] (the test
// plans' table): where a release leaves the box held up.
inline geometry::SupportSurface tableSurface(double z) {
  geometry::SupportSurface table;
  table.id = "table";
  table.normal = Eigen::Vector3d::UnitZ();
  table.offset = -z;
  table.height = z;
  table.polygon = {{0.15, -0.6, z}, {0.75, -0.6, z}, {0.75, 0.6, z}, {0.15, 0.6, z}};
  return table;
}

// One transit of the right arm from the initial pose into its own chest: within every joint
// limit, but RARM_JOINT1's link runs into CHEST_JOINT0's on the way.
inline planning::Plan selfCollidingPlan(const geometry::RobotModel& robot) {
  const Eigen::VectorXd start = robot.namedPose("initial");
  Eigen::VectorXd folded = start;
  const auto& rarm = robot.groupNamed("rarm");
  Eigen::VectorXd arm(6);
  arm << 1.0, -1.0, -2.7, 0.0, 0.0, 0.0;
  geometry::setGroupValues(rarm, arm, folded);
  planning::Plan plan;
  plan.style = "right";
  plan.steps = {{planning::StepKind::kTransit, "right", std::nullopt, std::nullopt, {start, folded}}};
  return plan;
}

}  // namespace cellplan::test

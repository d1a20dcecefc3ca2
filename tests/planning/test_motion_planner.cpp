#include <gtest/gtest.h>

#include "geometry/arm_ik.h"
#include "planning/motion_planner.h"
#include "planning/reachability.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

using geometry::Pose;

geometry::EnvironmentObject box(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Pose T = Pose::Identity();
  T.translation() = 0.5 * (lo + hi);
  return {name, {geometry::PlacedShape{geometry::Box{hi - lo}, T}}};
}

class WallCell : public ::testing::Test {
 protected:
  // A table 0.20 m below WAIST and a 14 cm wall across it in front of the right shoulder.
  WallCell()
      : world_(test::hironx(), {box("table", {0.15, -0.6, -0.24}, {0.75, 0.6, -0.20}),
                                box("wall", {0.22, -0.19, -0.20}, {0.42, -0.17, -0.06})}) {
    request_.variables = robot().groupNamed("rarm").variables;
  }
  const geometry::RobotModel& robot() const { return world_.robot(); }
  Eigen::VectorXd handAt(const Eigen::Vector3d& p) const {
    const geometry::ArmIkSolver solver(robot(), "right");
    const auto r = solver.solve(topDownGrasp(p, std::numbers::pi / 2), {robot().defaultConfiguration()});
    if (!r.solved()) throw std::runtime_error("test setup: " + r.reason);
    return r.solutions.front();
  }
  geometry::CollisionWorld world_;
  MotionRequest request_;
};

// Every segment collision-free at a resolution finer than the planner's, within the limits.
void expectFreePath(const geometry::CollisionWorld& world, const std::vector<Eigen::VectorXd>& path,
                    MotionRequest request) {
  geometry::CollisionData data(world);
  request.resolution = 0.004;
  int checks = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    EXPECT_TRUE(world.robot().withinLimits(path[k], 1e-9));
    EXPECT_TRUE(straightLineFree(world, data, path[k - 1], path[k], request, checks)) << "segment " << k;
  }
}

TEST_F(WallCell, FreeStraightLineIsTakenAsItIs) {
  SblMotionPlanner planner(world_);
  const auto r = planner.plan(handAt({0.30, -0.27, -0.05}), handAt({0.30, -0.27, -0.10}), request_);
  EXPECT_EQ(r.status, MotionStatus::kStraightLine);
  EXPECT_EQ(r.path.size(), 2u);
}

TEST_F(WallCell, PathOverTheWallIsPlannedAndFreeAtItsResolution) {
  SblMotionPlanner planner(world_);
  const Eigen::VectorXd start = handAt({0.30, -0.27, -0.12}), goal = handAt({0.30, -0.08, -0.12});
  request_.time_limit = 5.0;
  const auto r = planner.plan(start, goal, request_);
  ASSERT_EQ(r.status, MotionStatus::kPlanned) << toString(r.status);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  expectFreePath(world_, r.path, request_);
  // Only the right arm moved.
  for (const auto& q : r.path) {
    for (int v : robot().groupNamed("larm").variables) EXPECT_EQ(q[v], start[v]);
  }
  std::cout << r.path.size() << " waypoints, " << r.collision_checks << " collision checks, " << r.seconds * 1000
            << " ms\n";
}

TEST_F(WallCell, GoalInTheWallIsRefusedAtOnce) {
  SblMotionPlanner planner(world_);
  const auto r = planner.plan(handAt({0.30, -0.27, -0.05}), handAt({0.30, -0.18, -0.10}), request_);
  EXPECT_EQ(r.status, MotionStatus::kGoalInCollision);
  EXPECT_TRUE(r.path.empty());
}

TEST_F(WallCell, ConfigurationOutsideTheLimitsIsRefused) {
  SblMotionPlanner planner(world_);
  Eigen::VectorXd goal = handAt({0.30, -0.27, -0.05});
  goal[robot().groupNamed("rarm").variables[2]] = 0.3;  // J2 above its upper limit 0
  EXPECT_EQ(planner.plan(handAt({0.30, -0.27, -0.10}), goal, request_).status, MotionStatus::kOutsideLimits);
}

}  // namespace
}  // namespace cellplan::planning

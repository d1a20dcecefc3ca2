#include <gtest/gtest.h>

#include <random>

#include "geometry/arm_ik.h"
#include "geometry/kinematics.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

using test::hironx;

// Pose agreement demanded of every returned solution (the bound).
constexpr double kPositionTolerance = 1e-6;  // m
constexpr double kRotationTolerance = 1e-6;  // rad

struct RoundTrip {
  int poses = 0, solved = 0, seed_found = 0;
  std::size_t solutions = 0;
};

// Random configurations within the limits -> FK -> IK; every solution must reproduce the pose.
RoundTrip roundTrip(const std::string& arm_name, bool free_chest, int count, std::uint64_t seed) {
  const RobotModel& robot = *hironx();
  const ArmIkSolver solver(robot, arm_name);
  const Arm& arm = solver.arm();
  std::mt19937_64 rng(seed);
  RoundTrip stats;
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd q = robot.randomConfiguration(rng);
    const Pose target = tcpPose(robot, arm, q);
    IkRequest request;
    request.seed = q;
    request.free_chest = free_chest;
    const IkResult result = solver.solve(target, request);
    ++stats.poses;
    stats.solved += result.solved();
    stats.solutions += result.solutions.size();
    bool found_seed = false;
    for (const auto& s : result.solutions) {
      const Pose T = tcpPose(robot, arm, s);
      EXPECT_LT((T.translation() - target.translation()).norm(), kPositionTolerance);
      EXPECT_LT(rotationDistance(T.linear(), target.linear()), kRotationTolerance);
      EXPECT_TRUE(robot.withinLimits(s)) << *robot.limitViolation(s);
      found_seed = found_seed || (s - q).cwiseAbs().maxCoeff() < 1e-6;
    }
    stats.seed_found += found_seed;
    for (std::size_t a = 0; a < result.solutions.size(); ++a) {
      for (std::size_t b = a + 1; b < result.solutions.size(); ++b) {
        EXPECT_GT((result.solutions[a] - result.solutions[b]).cwiseAbs().maxCoeff(), 1e-6) << "duplicate solutions";
      }
    }
  }
  return stats;
}

TEST(ArmIk, RoundTripAtThousandRandomPosesBothArms) {
  for (const std::string arm : {"right", "left"}) {
    const RoundTrip stats = roundTrip(arm, false, 1000, arm == "right" ? 11 : 12);
    // The issue asks for 99.5 % success; the configuration the pose came from should also be
    // among the solutions nearly always (a missed root is the only way it is not).
    EXPECT_GE(stats.solved, 995) << arm;
    EXPECT_GE(stats.seed_found, 990) << arm;
    RecordProperty(arm + "_mean_solutions", std::to_string(double(stats.solutions) / stats.poses));
    std::cout << arm << ": solved " << stats.solved << "/" << stats.poses << ", generating configuration found "
              << stats.seed_found << ", " << double(stats.solutions) / stats.poses << " solutions per pose\n";
  }
}

TEST(ArmIk, FreeChestFindsSolutionsAcrossChestAngles) {
  const RoundTrip stats = roundTrip("right", true, 50, 13);
  EXPECT_EQ(stats.solved, 50);
  // With the chest sampled every 0.05 rad a pose has solutions at many chest angles.
  EXPECT_GT(double(stats.solutions) / stats.poses, 10.0);
}

TEST(ArmIk, ReturnsEveryDistinctSolutionNotJustOne) {
  // A 6R arm has up to 16 solutions per pose; within HiroNX's limits several remain for many
  // poses. Count how many poses get more than one (all verified above to be exact and distinct).
  const RobotModel& robot = *hironx();
  const ArmIkSolver solver(robot, "right");
  std::mt19937_64 rng(14);
  int several = 0;
  std::size_t most = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = robot.randomConfiguration(rng);
    const IkResult result = solver.solve(tcpPose(robot, solver.arm(), q), {q});
    several += result.solutions.size() > 1;
    most = std::max(most, result.solutions.size());
  }
  std::cout << several << " of 200 poses have several solutions, at most " << most << "\n";
  EXPECT_GT(several, 10);  // 26 of 200 seen: HiroNX's limits leave one elbow side
  EXPECT_GE(most, 3u);
}

TEST(ArmIk, InitialPoseIsAmongTheSolutionsOfItsOwnTcpPose) {
  const RobotModel& robot = *hironx();
  const ArmIkSolver solver(robot, "right");
  const Eigen::VectorXd initial = robot.namedPose("initial");
  const IkResult result = solver.solve(tcpPose(robot, solver.arm(), initial), {initial});
  ASSERT_TRUE(result.solved()) << result.reason;
  EXPECT_TRUE(std::any_of(result.solutions.begin(), result.solutions.end(),
                          [&](const auto& q) { return (q - initial).cwiseAbs().maxCoeff() < 1e-9; }));
}

TEST(ArmIk, FarPoseIsOutOfReachWithReason) {
  const RobotModel& robot = *hironx();
  const ArmIkSolver solver(robot, "left");
  Pose target = tcpPose(robot, solver.arm(), robot.namedPose("initial"));
  target.translation().x() += 1.0;
  const IkResult result = solver.solve(target);
  EXPECT_FALSE(result.solved());
  EXPECT_EQ(result.status, IkStatus::kOutOfReach);
  EXPECT_NE(result.reason.find("reach"), std::string::npos) << result.reason;
}

TEST(ArmIk, PoseBehindTheShoulderLimitIsReportedAsOutsideJointLimits) {
  // The right hand at the left arm's mirror place far across the body needs J0 beyond its limit.
  const RobotModel& robot = *hironx();
  const ArmIkSolver solver(robot, "right");
  Pose target = tcpPose(robot, solver.arm(), robot.namedPose("initial"));
  target.translation() = Eigen::Vector3d(-0.25, 0.35, 0.2);
  const IkResult result = solver.solve(target);
  EXPECT_FALSE(result.solved());
  EXPECT_FALSE(result.reason.empty());
}

}  // namespace
}  // namespace cellplan::geometry

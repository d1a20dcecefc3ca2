// NEXTAGE OPEN, the second robot: HiroNX's kinematics but for the values of its public model
// (tork-a/rtmros_nextage, nextage_description/urdf/NextageOpen.urdf), which the expected values
// below are copied from.

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/arm_ik.h"
#include "geometry/kinematics.h"
#include "geometry/robot_loader.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

std::shared_ptr<const RobotModel> nextage() {
  static const auto model = loadRobot(test::datasetsDir() / "robots/nextage/nextage.robot.json");
  return model;
}

TEST(NextageModel, JointValuesAreThePublicModels) {
  const RobotModel& nx = *nextage();
  EXPECT_EQ(nx.name(), "NextageOpen");
  for (const char* side : {"RARM", "LARM"}) {
    const Joint& j5 = nx.joint(nx.jointNamed(std::string(side) + "_JOINT5"));
    EXPECT_NEAR((j5.T_parent_joint.translation() - Eigen::Vector3d(-0.047, 0, -0.09)).norm(), 0.0, 1e-15) << side;
  }
  const auto limits = [&](const char* name) { return nx.joint(nx.jointNamed(name)).limits; };
  EXPECT_EQ(limits("CHEST_JOINT0").lower, -2.84489);
  EXPECT_EQ(limits("CHEST_JOINT0").velocity, 1.91986);
  EXPECT_EQ(limits("LARM_JOINT3").lower, -1.8326);  // mirrored, unlike HiroNX's model
  EXPECT_EQ(limits("LARM_JOINT3").upper, 2.87979);
  EXPECT_EQ(limits("RARM_JOINT3").lower, -2.87979);
  EXPECT_EQ(limits("RARM_JOINT2").velocity, 3.75246);
  EXPECT_EQ(limits("LARM_JOINT2").velocity, 3.9968);
  EXPECT_EQ(limits("RARM_JOINT5").velocity, 5.23599);
  EXPECT_EQ(nx.description().controller->cycle_s, 0.005);
  EXPECT_EQ(nx.description().controller->hands, RobotDescription::HandCalls::kGripper);
}

// At a pose away from zero, every link up to J4 is where HiroNX's is, and from J5 on each is
// displaced by exactly 7 mm along -x of J4's link (the J5 origin's difference), rotations equal.
TEST(NextageModel, ForwardKinematicsDiffersFromHiroNXsExactlyByTheJ5Offset) {
  const RobotModel& nx = *nextage();
  const RobotModel& hx = *test::hironx();
  Eigen::VectorXd q = hx.namedPose("initial");
  q[hx.groupNamed("torso").variables[0]] = 0.3;
  for (const char* arm : {"rarm", "larm"}) {
    const auto& g = hx.groupNamed(arm);
    for (std::size_t i = 0; i < g.variables.size(); ++i) q[g.variables[i]] += 0.1 * static_cast<double>(i + 1);
  }
  ASSERT_TRUE(hx.withinLimits(q));
  ASSERT_TRUE(nx.withinLimits(q));
  KinematicsData dx(hx), dn(nx);
  forwardKinematics(hx, q, dx);
  forwardKinematics(nx, q, dn);
  for (const char* side : {"RARM", "LARM"}) {
    const std::string s(side);
    const Pose& j4 = dx.linkPose(hx.linkNamed(s + "_JOINT4_Link"));
    EXPECT_LT((dn.linkPose(nx.linkNamed(s + "_JOINT4_Link")).matrix() - j4.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::Vector3d offset = j4.linear() * Eigen::Vector3d(-0.007, 0, 0);
    for (const std::string& link : {s + "_JOINT5_Link", s + "_TCP"}) {
      const Pose& a = dx.linkPose(hx.linkNamed(link));
      const Pose& b = dn.linkPose(nx.linkNamed(link));
      EXPECT_LT((b.translation() - a.translation() - offset).norm(), 1e-12) << link;
      EXPECT_NEAR((b.translation() - a.translation()).norm(), 0.007, 1e-12) << link;
      EXPECT_LT((b.linear() - a.linear()).cwiseAbs().maxCoeff(), 1e-15) << link;
    }
  }
}

// The closed-form IK serves NEXTAGE's arm as it does HiroNX's: its solutions reach the pose.
TEST(NextageModel, ArmIkSolvesWithTheLongerWrist) {
  const RobotModel& nx = *nextage();
  const Eigen::VectorXd q0 = nx.namedPose("initial");
  for (const char* arm : {"right", "left"}) {
    const Pose target = linkPose(nx, nx.armNamed(arm).tcp, q0);
    const ArmIkSolver solver(nx, arm);
    const auto r = solver.solve(target, {q0});
    ASSERT_TRUE(r.solved()) << arm << ": " << r.reason;
    for (const auto& q : r.solutions) {
      const Pose reached = linkPose(nx, nx.armNamed(arm).tcp, q);
      EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-9) << arm;
    }
  }
}

}  // namespace
}  // namespace cellplan::geometry

// Forward kinematics of the project's HiroNX model against the public reference URDF, walked
// here by an independent implementation over urdfdom's own types.

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "geometry/kinematics.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

using test::hironx;

Eigen::Isometry3d toEigen(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
  T.translation() << p.position.x, p.position.y, p.position.z;
  return T;
}

// Child-link poses of every joint of a urdfdom model, by recursion from the root.
void referenceFk(const urdf::Link& link, const Eigen::Isometry3d& T_root_link, const std::map<std::string, double>& q,
                 std::map<std::string, Eigen::Isometry3d>& out) {
  for (const auto& joint : link.child_joints) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    const double value = q.count(joint->name) ? q.at(joint->name) : 0.0;
    if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS) {
      motion.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
    }
    const Eigen::Isometry3d T = T_root_link * toEigen(joint->parent_to_joint_origin_transform) * motion;
    out[joint->name] = T;
    for (const auto& child : link.child_links) {
      if (child->name == joint->child_link_name) referenceFk(*child, T, q, out);
    }
  }
}

urdf::ModelInterfaceSharedPtr readReference() {
  std::ifstream in(test::referenceUrdf());
  std::stringstream xml;
  xml << in.rdbuf();
  return urdf::parseURDF(xml.str());
}

class ReferenceModel : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(test::referenceUrdf())) {
      GTEST_SKIP() << "reference URDF not found at " << test::referenceUrdf() << " (../shared is absent)";
    }
    reference_ = readReference();
    ASSERT_TRUE(reference_) << "cannot parse " << test::referenceUrdf();
  }
  urdf::ModelInterfaceSharedPtr reference_;
};

TEST_F(ReferenceModel, EveryJointFrameMatchesAtThousandRandomConfigurations) {
  const RobotModel& robot = *hironx();
  // Our model replaces the reference's four-joint finger hands by a parallel gripper; every other
  // joint (chest, head, both arms: 15) must be there under the same name.
  std::vector<std::pair<std::string, JointId>> common;
  for (const auto& [name, joint] : reference_->joints_) {
    if (name.find("HAND_JOINT") != std::string::npos) continue;
    const auto id = robot.findJoint(name);
    ASSERT_TRUE(id.has_value()) << "our model lacks joint " << name;
    common.emplace_back(name, *id);
  }
  ASSERT_EQ(common.size(), 15u);

  std::mt19937_64 rng(7);
  KinematicsData data(robot);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::VectorXd q = robot.randomConfiguration(rng);
    std::map<std::string, double> values;
    for (int v = 0; v < robot.variableCount(); ++v) values[robot.variableName(v)] = q[v];
    std::map<std::string, Eigen::Isometry3d> expected;
    referenceFk(*reference_->getRoot(), Eigen::Isometry3d::Identity(), values, expected);
    forwardKinematics(robot, q, data);
    for (const auto& [name, id] : common) {
      const Eigen::Isometry3d& T = data.linkPose(robot.joint(id).child);
      const double error = (T.matrix() - expected.at(name).matrix()).cwiseAbs().maxCoeff();
      worst = std::max(worst, error);
      ASSERT_LT(error, 1e-9) << name << " at configuration " << i;
    }
  }
  std::cout << "largest difference of a joint frame entry: " << worst << "\n";
}

TEST_F(ReferenceModel, PositionLimitsAndAxesAreTheReferenceOnesAndVelocitiesTheRealOnes) {
  const RobotModel& robot = *hironx();
  for (const auto& [name, ref] : reference_->joints_) {
    if (name.find("HAND_JOINT") != std::string::npos) continue;
    const Joint& j = robot.joint(robot.jointNamed(name));
    EXPECT_EQ(j.limits.lower, ref->limits->lower) << name;
    EXPECT_EQ(j.limits.upper, ref->limits->upper) << name;
    EXPECT_NEAR((j.axis - Eigen::Vector3d(ref->axis.x, ref->axis.y, ref->axis.z)).norm(), 0.0, 1e-12) << name;
    EXPECT_GT(j.limits.velocity, 1.0) << name << ": the reference's 0.5 rad/s is a placeholder";
  }
  // Spot checks of the real limits (reference README): right J2 3.752, left J2 3.997, J5 5.236 rad/s.
  EXPECT_EQ(robot.joint(robot.jointNamed("RARM_JOINT2")).limits.velocity, 3.752);
  EXPECT_EQ(robot.joint(robot.jointNamed("LARM_JOINT2")).limits.velocity, 3.997);
  EXPECT_EQ(robot.joint(robot.jointNamed("LARM_JOINT5")).limits.velocity, 5.236);
}

TEST(Kinematics, InitialPosePutsTheRightWristWhereTheRealRobotHasIt) {
  // Reference README: at goInitial the right J5 link is at about (0.3256, -0.1824, 0.0676) m.
  // That z is the NEXTAGE variant's, whose J5 origin sits 7 mm further along J4's -x axis (-0.047
  // instead of -0.04); at this pose J4's x axis points straight up, so NEXTAGE's J5 is 7 mm lower
  // than HiroNX's. x and y do not depend on it.
  const RobotModel& robot = *hironx();
  const Pose T_wrist = linkPose(robot, robot.linkNamed("RARM_JOINT4_Link"), robot.namedPose("initial"));
  ASSERT_GT(T_wrist.linear().col(0).z(), 0.99);  // J4's x axis points up
  const Pose T = linkPose(robot, robot.linkNamed("RARM_JOINT5_Link"), robot.namedPose("initial"));
  EXPECT_NEAR(T.translation().x(), 0.3256, 5e-4);
  EXPECT_NEAR(T.translation().y(), -0.1824, 5e-4);
  EXPECT_NEAR(T.translation().z(), 0.0676 + 0.007, 5e-4);
}

TEST(Kinematics, ArmChainAndLinkChainAgreeWithFullForwardKinematics) {
  const RobotModel& robot = *hironx();
  std::mt19937_64 rng(8);
  KinematicsData data(robot);
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd q = robot.randomConfiguration(rng);
    forwardKinematics(robot, q, data);
    for (const auto& arm : robot.arms()) {
      EXPECT_TRUE(tcpPose(robot, arm, q).isApprox(data.linkPose(arm.tcp), 1e-12));
    }
    for (std::size_t l = 0; l < robot.links().size(); ++l) {
      const LinkId id(static_cast<std::uint32_t>(l));
      EXPECT_TRUE(linkPose(robot, id, q).isApprox(data.linkPose(id), 1e-12)) << robot.link(id).name;
    }
  }
}

TEST(Kinematics, FingersOpenSymmetricallyAboutTheTcp) {
  const RobotModel& robot = *hironx();
  Eigen::VectorXd q = robot.namedPose("initial");
  const int finger = *robot.joint(robot.jointNamed("RHAND_FINGER_JOINT0")).variable;
  q[finger] = 0.03;  // 60 mm opening
  const Arm& arm = robot.armNamed("right");
  const Pose T_tcp = tcpPose(robot, arm, q);
  const Pose A = T_tcp.inverse() * linkPose(robot, robot.linkNamed("RHAND_FINGER0_Link"), q);
  const Pose B = T_tcp.inverse() * linkPose(robot, robot.linkNamed("RHAND_FINGER1_Link"), q);
  // The fingers move along the TCP's y (closing) axis, opposite each other.
  EXPECT_NEAR(A.translation().y(), 0.03, 1e-12);
  EXPECT_NEAR(B.translation().y(), -0.03, 1e-12);
  // The approach axis z of the TCP points away from the wrist, out of the palm.
  const Pose T5 = linkPose(robot, robot.linkNamed("RARM_JOINT5_Link"), q);
  EXPECT_GT((T_tcp.translation() - T5.translation()).dot(T_tcp.linear().col(2)), 0.05);
}

}  // namespace
}  // namespace cellplan::geometry

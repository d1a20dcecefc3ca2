// The messages the project carries (execution/ros_msgs), generated at build time by gencpp, hold
// upstream's md5sums: what ROS compares when a publisher and a subscriber, or an action client and
// server, connect. A field out of place here would make hrpsys_ros_bridge refuse us.
//
// The upstream sums, and where they were read (the generated code of the released packages):
// - control_msgs 1.5 (ROS 1 melodic/noetic), FollowJointTrajectory and JointTolerance: the
//   sums published in rosserial's generated control_msgs headers and other ROS 1 client
//   libraries' generated code (FollowJointTrajectoryAction bc4f9b74..., Goal 69636787...,
//   JointTolerance f544fe9c...).
// - moveit_msgs 0.10 (melodic): DisplayTrajectory c3c03926... as rosserial's and Iviz's
//   generated moveit_msgs give it (Iviz's carries the full definition, which is the one
//   execution/ros_msgs holds); RobotTrajectory and RobotState as generated from it.
// (moveit_msgs 0.11 for noetic added fields to CollisionObject, which changes DisplayTrajectory's
// sum: a noetic RViz would need those; HiroNX cells run melodic's.)

#include <control_msgs/FollowJointTrajectoryAction.h>
#include <control_msgs/JointTolerance.h>
#include <gtest/gtest.h>
#include <moveit_msgs/DisplayTrajectory.h>

#include <string>

namespace {

template <typename Message>
std::string md5() {
  return ros::message_traits::MD5Sum<Message>::value();
}
template <typename Message>
std::string type() {
  return ros::message_traits::DataType<Message>::value();
}

TEST(RosMessages, FollowJointTrajectoryHasUpstreamsMd5sums) {
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryAction>(), "bc4f9b743838566551c0390c65f1a248");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryActionGoal>(), "cff5c1d533bf2f82dd0138d57f4304bb");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryActionResult>(), "c4fb3b000dc9da4fd99699380efcc5d9");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryActionFeedback>(), "d8920dc4eae9fc107e00999cce4be641");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryGoal>(), "69636787b6ecbde4d61d711979bc7ecb");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryResult>(), "493383b18409bfb604b4e26c676401d2");
  EXPECT_EQ(md5<control_msgs::FollowJointTrajectoryFeedback>(), "10817c60c2486ef6b33e97dcd87f4474");
  EXPECT_EQ(md5<control_msgs::JointTolerance>(), "f544fe9c16cf04547e135dd6063ff5be");
  EXPECT_EQ(type<control_msgs::FollowJointTrajectoryActionGoal>(), "control_msgs/FollowJointTrajectoryActionGoal");
}

TEST(RosMessages, DisplayTrajectoryHasUpstreamsMd5sums) {
  EXPECT_EQ(md5<moveit_msgs::DisplayTrajectory>(), "c3c039261ab9e8a11457dac56b6316c8");
  EXPECT_EQ(md5<moveit_msgs::RobotTrajectory>(), "dfa9556423d709a3729bcef664bddf67");
  EXPECT_EQ(md5<moveit_msgs::RobotState>(), "217a2e8e5547f4162b13a37db9cb4da4");
  EXPECT_EQ(type<moveit_msgs::DisplayTrajectory>(), "moveit_msgs/DisplayTrajectory");
}

// The generated types carry Debian's own messages as they are: a goal's trajectory is
// trajectory_msgs/JointTrajectory, whose sum is Debian's.
TEST(RosMessages, GoalEmbedsDebiansJointTrajectory) {
  EXPECT_EQ(md5<trajectory_msgs::JointTrajectory>(), "65b4f94a94d1ed67169da35a02f33d3f");
  control_msgs::FollowJointTrajectoryGoal goal;
  goal.trajectory.joint_names = {"RARM_JOINT0"};
  EXPECT_GT(ros::serialization::serializationLength(goal), 0u);
}

}  // namespace

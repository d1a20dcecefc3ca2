#pragma once
// What the ROS controller and the ROS side of hironx-sim share (ROS types: C++17 target only):
// a group's points as a trajectory_msgs/JointTrajectory and back, the joint angles from a
// sensor_msgs/JointState, and the ControllerError code carried in a result's error_string.

#include <control_msgs/FollowJointTrajectoryAction.h>
#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <optional>
#include <string>
#include <vector>

#include "execution/controller.h"
#include "geometry/robot_model.h"

namespace cellplan::execution::ros1 {

// Joins the ROS graph of ROS_MASTER_URI as `node` (once per process; later calls check the
// master only): no rosout, no SIGINT handler of roscpp's (the program keeps its own). Throws
// ControllerError kConnection when no master answers within timeout_s.
void joinRos(const std::string& node, double timeout_s);

// angles[i] reached tms[i] seconds after angles[i-1] (the first after the start): the points'
// time_from_start are the running sums. Joint names are the robot's variable names.
trajectory_msgs::JointTrajectory groupTrajectory(const geometry::RobotModel& robot, const geometry::JointGroup& group,
                                                 const std::vector<Eigen::VectorXd>& angles,
                                                 const std::vector<double>& tms);

// The inverse, in the group's own joint order whatever the message's: throws ControllerError
// (kInvalidParams) for joints that are not the group's, a point of the wrong size, times that do
// not increase, or values that are not finite.
void groupPoints(const geometry::RobotModel& robot, const geometry::JointGroup& group,
                 const trajectory_msgs::JointTrajectory& t, std::vector<Eigen::VectorXd>& angles,
                 std::vector<double>& tms);

// The message's angles written into q for the joints it names; seen[v] marks the ones it had.
// Throws ControllerError (-32603) for a malformed message (sizes differ, values not finite).
void readJointState(const geometry::RobotModel& robot, const sensor_msgs::JointState& m, Eigen::VectorXd& q,
                    std::vector<bool>& seen);

// error_string = "[code] reason": the controller's error code kept across ROS.
std::string encodeError(const ControllerError& e);
// The ControllerError of a goal that was rejected or aborted (see ros_controller.h for the mapping).
// error_code: control_msgs' (FollowJointTrajectoryResult); what: the goal, said first.
ControllerError decodeError(int error_code, const std::string& error_string, const std::string& what);

}  // namespace cellplan::execution::ros1

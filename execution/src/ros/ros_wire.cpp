#include "ros_wire.h"

#include <ros/ros.h>

#include <cmath>
#include <cstdlib>

#include "execution/command_check.h"
#include "execution/ros_controller.h"

namespace cellplan::execution::ros1 {

void joinRos(const std::string& node, double timeout_s) {
  if (!ros::isInitialized()) {
    ros::M_string remappings;
    ros::init(remappings, node,
              ros::init_options::NoSigintHandler | ros::init_options::NoRosout | ros::init_options::AnonymousName);
  }
  // Without a master, roscpp retries its registrations for ever: bounded here, and checked first.
  ros::master::setRetryTimeout(ros::WallDuration(timeout_s));
  const auto deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (!ros::master::check()) {
    if (ros::WallTime::now() > deadline)
      throw ControllerError(ControllerError::kConnection,
                            "no ROS master answers at " + ros::master::getURI() + " (ROS_MASTER_URI)");
    ros::WallDuration(0.05).sleep();
  }
  ros::start();
}

trajectory_msgs::JointTrajectory groupTrajectory(const geometry::RobotModel& robot, const geometry::JointGroup& group,
                                                 const std::vector<Eigen::VectorXd>& angles,
                                                 const std::vector<double>& tms) {
  trajectory_msgs::JointTrajectory t;
  for (int v : group.variables) t.joint_names.push_back(robot.variableName(v));
  double time = 0.0;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    time += tms.at(k);
    trajectory_msgs::JointTrajectoryPoint p;
    p.positions.assign(angles[k].data(), angles[k].data() + angles[k].size());
    p.time_from_start = ros::Duration(time);
    t.points.push_back(std::move(p));
  }
  return t;  // header.stamp 0: start now, as hrpsys_ros_bridge reads it
}

void groupPoints(const geometry::RobotModel& robot, const geometry::JointGroup& group,
                 const trajectory_msgs::JointTrajectory& t, std::vector<Eigen::VectorXd>& angles,
                 std::vector<double>& tms) {
  const auto invalid = [&](const std::string& why) { throw ControllerError(kInvalidParams, group.name + ": " + why); };
  const std::size_t n = group.variables.size();
  if (t.joint_names.size() != n)
    invalid("expected its " + std::to_string(n) + " joints, the goal names " + std::to_string(t.joint_names.size()));
  std::vector<std::size_t> column(n, n);  // the message's index of each of the group's joints
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      if (t.joint_names[j] == robot.variableName(group.variables[i])) column[i] = j;
    if (column[i] == n) invalid("the goal does not name " + robot.variableName(group.variables[i]));
  }
  if (t.points.empty()) invalid("the goal has no points");
  double before = 0.0;
  angles.clear(), tms.clear();
  for (std::size_t k = 0; k < t.points.size(); ++k) {
    const auto& p = t.points[k];
    const double time = p.time_from_start.toSec();
    if (p.positions.size() != n)
      invalid("point " + std::to_string(k) + " has " + std::to_string(p.positions.size()) + " positions");
    if (!std::isfinite(time) || !(time > before))
      invalid("point " + std::to_string(k) + ": time_from_start must increase from 0");
    Eigen::VectorXd a(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) a[static_cast<Eigen::Index>(i)] = p.positions[column[i]];
    if (!a.allFinite()) invalid("point " + std::to_string(k) + " has a value that is not finite");
    angles.push_back(a);
    tms.push_back(time - before);
    before = time;
  }
}

void readJointState(const geometry::RobotModel& robot, const sensor_msgs::JointState& m, Eigen::VectorXd& q,
                    std::vector<bool>& seen) {
  if (m.name.size() != m.position.size())
    throw ControllerError(-32603, "/joint_states names " + std::to_string(m.name.size()) + " joints and gives " +
                                      std::to_string(m.position.size()) + " positions");
  for (std::size_t j = 0; j < m.name.size(); ++j) {
    if (!std::isfinite(m.position[j])) throw ControllerError(-32603, "/joint_states: " + m.name[j] + " is not finite");
    for (int v = 0; v < robot.variableCount(); ++v) {
      if (robot.variableName(v) != m.name[j]) continue;
      q[v] = m.position[j];
      seen[static_cast<std::size_t>(v)] = true;
    }
  }
}

std::string encodeError(const ControllerError& e) { return "[" + std::to_string(e.code()) + "] " + e.what(); }

ControllerError decodeError(int error_code, const std::string& s, const std::string& what) {
  if (s.size() > 3 && s[0] == '[') {
    char* end = nullptr;
    const long code = std::strtol(s.c_str() + 1, &end, 10);
    if (end && end[0] == ']' && end[1] == ' ')
      return ControllerError(static_cast<int>(code), what + ": " + std::string(end + 2));
  }
  using R = control_msgs::FollowJointTrajectoryResult;
  const int code = error_code == R::INVALID_JOINTS ? kInvalidParams : ControllerError::kLimit;
  return ControllerError(code, what + " (error_code " + std::to_string(error_code) + ")" + (s.empty() ? "" : ": " + s));
}

}  // namespace cellplan::execution::ros1

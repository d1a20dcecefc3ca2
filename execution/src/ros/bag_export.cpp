#include "execution/bag_export.h"

#include <moveit_msgs/DisplayTrajectory.h>
#include <rosbag/bag.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>

#include "geometry/errors.h"
#include "ros_module.h"

namespace cellplan::execution {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> jointNames(const geometry::RobotModel& robot) {
  std::vector<std::string> names;
  for (int v = 0; v < robot.variableCount(); ++v) names.push_back(robot.variableName(v));
  return names;
}

trajectory_msgs::JointTrajectoryPoint point(const Eigen::VectorXd& q, double t) {
  trajectory_msgs::JointTrajectoryPoint p;
  p.positions.assign(q.data(), q.data() + q.size());
  p.time_from_start = ros::Duration(t);
  return p;
}

geometry_msgs::Point position(const Eigen::Vector3d& p) {
  geometry_msgs::Point m;
  m.x = p.x(), m.y = p.y(), m.z = p.z();
  return m;
}

visualization_msgs::MarkerArray objectMarkers(const std::vector<Eigen::Vector3d>& path, const ros::Time& stamp) {
  visualization_msgs::MarkerArray markers;
  const auto marker = [&](int id, int type, double size, float r, float g, float b) {
    visualization_msgs::Marker m;
    m.header.frame_id = "WAIST";
    m.header.stamp = stamp;
    m.ns = "cellplan_object_path";
    m.id = id, m.type = type, m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = size;
    m.color.r = r, m.color.g = g, m.color.b = b, m.color.a = 1.0f;
    return m;
  };
  visualization_msgs::Marker line = marker(0, visualization_msgs::Marker::LINE_STRIP, 0.005, 1.0f, 0.6f, 0.0f);
  for (const auto& p : path) line.points.push_back(position(p));
  markers.markers.push_back(line);
  visualization_msgs::Marker start = marker(1, visualization_msgs::Marker::SPHERE, 0.02, 0.2f, 0.4f, 1.0f);
  start.pose.position = position(path.front());
  markers.markers.push_back(start);
  visualization_msgs::Marker end = marker(2, visualization_msgs::Marker::SPHERE, 0.02, 0.1f, 0.8f, 0.2f);
  end.pose.position = position(path.back());
  markers.markers.push_back(end);
  return markers;
}

}  // namespace

double writePlanBagInModule(const fs::path& file, const MotionChecker& checker, const planning::Plan& plan,
                            const TimingLimits& limits, const std::vector<Eigen::Vector3d>& object_path,
                            double sample_period) {
  checkPlan(checker, plan, limits, sample_period);
  const geometry::RobotModel& robot = checker.robot();
  // Stamped with the time of writing, as a recording would be; the points' times are the plan's.
  const double now_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const ros::Time stamp(now_s);

  trajectory_msgs::JointTrajectory whole;
  whole.header.stamp = stamp;
  whole.joint_names = jointNames(robot);
  moveit_msgs::DisplayTrajectory display;
  display.model_id = robot.name();
  display.trajectory_start.joint_state.header.stamp = stamp;
  display.trajectory_start.joint_state.name = whole.joint_names;
  const Eigen::VectorXd& first = plan.steps.front().path.front();
  display.trajectory_start.joint_state.position.assign(first.data(), first.data() + first.size());
  double start = 0.0;
  for (const auto& step : plan.steps) {
    const TimedPath timed = parameterize(step.path, limits);
    moveit_msgs::RobotTrajectory part;
    part.joint_trajectory.header.stamp = stamp;
    part.joint_trajectory.joint_names = whole.joint_names;
    double t = 0.0;  // executedPoints gives each point's segment duration: the times are their sums
    for (const auto& [segment, q] : executedPoints(timed, sample_period)) {
      t += segment;
      part.joint_trajectory.points.push_back(point(q, t));
      // One time line: a step's first point is the previous step's last (the same configuration).
      if (t > 0.0 || whole.points.empty()) whole.points.push_back(point(q, start + t));
    }
    display.trajectory.push_back(std::move(part));
    start += timed.duration();
  }

  const fs::path tmp = file.string() + ".tmp";
  try {
    rosbag::Bag bag(tmp.string(), rosbag::bagmode::Write);
    bag.write(kBagTrajectoryTopic, stamp, whole);
    bag.write(kBagDisplayTopic, stamp, display);
    if (!object_path.empty()) bag.write(kBagObjectTopic, stamp, objectMarkers(object_path, stamp));
    bag.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw geometry::InputError(file.string() + ": cannot write the bag (" + e.what() + ")");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw geometry::InputError(file.string() + ": cannot write the bag (" + ec.message() + ")");
  }
  return start;
}

}  // namespace cellplan::execution

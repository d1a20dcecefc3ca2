#pragma once
// A pose as a tf message, for the code that writes bags (bag_writer.cpp, the tests' fixture bags).
// Speaks ROS: C++17 translation units only.
#include <geometry_msgs/TransformStamped.h>

#include <Eigen/Geometry>
#include <string>

namespace cellplan::recorder {

geometry_msgs::TransformStamped transformMessage(const std::string& parent, const std::string& child,
                                                 const ros::Time& stamp, const Eigen::Isometry3d& T_parent_child);

}  // namespace cellplan::recorder

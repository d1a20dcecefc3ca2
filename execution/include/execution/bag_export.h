#pragma once
// A plan as a ROS 1 bag (format 2.0), for an RViz user to replay (`rosbag play OUT.bag`):
//   /cellplan/joint_trajectory       trajectory_msgs/JointTrajectory: every joint of the robot, the
//                                    whole plan on one time line, the points the controller is sent
//                                    (every sample_period and at the end of each step);
//   /move_group/display_planned_path moveit_msgs/DisplayTrajectory: model_id the robot's URDF name,
//                                    one RobotTrajectory per step, trajectory_start the first
//                                    configuration (what MoveIt's Trajectory display replays);
//   /cellplan/object_path            visualization_msgs/MarkerArray in frame WAIST: the object's
//                                    path as a line strip (id 0), its start (id 1) and end (id 2).
// The plan passes the motion check first (checkPlan, as every route to a robot): ControllerError
// when it does not, with nothing written. The bag appears whole or not at all (written beside,
// then renamed); a file that cannot be written is geometry::InputError naming it.

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

inline constexpr const char* kBagTrajectoryTopic = "/cellplan/joint_trajectory";
inline constexpr const char* kBagDisplayTopic = "/move_group/display_planned_path";
inline constexpr const char* kBagObjectTopic = "/cellplan/object_path";

// object_path: the object's positions in WAIST along the plan (may be empty: no marker topic).
// Returns the plan's motion time (s).
double writePlanBag(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                    const TimingLimits& limits, const std::vector<Eigen::Vector3d>& object_path,
                    double sample_period = 0.05);

}  // namespace cellplan::execution

#pragma once
// hironx-sim --ros: the simulated controller on the ROS graph of ROS_MASTER_URI, as a HiroNX with
// hrpsys_ros_bridge offers itself (the interface ros_controller.h describes):
//   - a control_msgs/FollowJointTrajectory action server per body group, at the names of
//     RosControllerOptions::actions. A goal whose joints, sizes or times are malformed is rejected
//     (INVALID_JOINTS / INVALID_GOAL); an accepted goal is checked as hironx-sim checks every
//     motion command (position and velocity limits, self-collision, the cell with --scene: the
//     same MotionModel::command) and aborted with the reason when it fails ("[code] reason" in
//     error_string), else it moves and succeeds when its group is still at the end. A second goal
//     for a group that is moving is rejected (busy). A cancel stops the group at once.
//   - cellplan_msgs/SetHandWidth at each hand's service, checked the same way;
//   - /joint_states at 100 Hz (positions and velocities of every joint).
// Every stop is a line on stderr. The JSON server's fault options (--record, --drop-after,
// --delay-ms, --alarm-after) and its connection options are not served here and are refused.

#include "execution/simulator.h"

namespace cellplan::execution {

// Serves until SIGINT or SIGTERM. Prints "hironx-sim serving ROS at MASTER_URI" once ready.
// Throws geometry::InputError for a bad option, robot or scene, or no master.
int runRosSimulator(const SimulatorOptions& options);

}  // namespace cellplan::execution

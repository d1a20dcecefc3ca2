#pragma once
// The execution interface over ROS 1, as a HiroNX (or NEXTAGE OPEN) cell with hrpsys_ros_bridge
// offers it, and as `hironx-sim --ros` serves it:
//   - one control_msgs/FollowJointTrajectory action server per joint group (names below), which
//     takes a group's trajectory, and answers it: succeeded, or rejected / aborted with the reason;
//   - /joint_states (sensor_msgs/JointState): the joint angles, the only source of the robot's state;
//   - a hand service per hand, cellplan_msgs/SetHandWidth at /<hand>/set_hand_width: the bridge
//     offers no ROS interface for HiroNX's hands (hironx_client.py drives them over RTM, through
//     hrpsys's ServoControllerService), so this is the smallest one of our own
//     (execution/ros_msgs/cellplan_msgs/srv/SetHandWidth.srv); a real cell needs a node serving it.
// Stop (clearOfGroup) cancels every goal of the group's server, from the caller's thread through a
// publisher of its own: no queued goal, callback or wait delays it, and it may be called from
// another thread while a wait runs (hironx-sim --ros stops an arm's hand with it).
//
// No state is claimed that was not seen: before the first /joint_states message, or when the last
// one is older than `stale_after_s`, jointAngles() and status() throw ControllerError kConnection
// saying so; a joint of the robot missing from /joint_states is named. While a goal runs, joint
// states that stop for `stale_after_s` end the wait at once with kConnection (a frozen controller),
// and a stop after it is not confirmed: the arms cannot be seen. The bridge publishes no
// servo state on ROS: status() reports the servos on once joint states arrive, and a goal the
// servos refuse comes back aborted with the controller's reason. servoOn/servoOff are not
// offered over ROS and throw (kServoOff) saying so.
//
// Errors: no master, a server or service that is not there or goes, or no answer in time:
// kConnection naming it. A goal rejected or aborted: the code in its error_string when it starts
// with "[code] " (hironx-sim's: kLimit, kCollision ...), else kLimit for INVALID_GOAL and the
// tolerance violations and kInvalidParams for INVALID_JOINTS; a goal cancelled (by a stop from
// anywhere): kStopped.

#include <map>
#include <memory>
#include <string>

#include "execution/controller.h"
#include "geometry/robot_model.h"

namespace cellplan::execution {

struct RosControllerOptions {
  // group -> its FollowJointTrajectory action; hrpsys_ros_bridge's names for HiroNX (hironx_ros_bridge).
  std::map<std::string, std::string> actions{{"rarm", "/rarm_controller/follow_joint_trajectory_action"},
                                             {"larm", "/larm_controller/follow_joint_trajectory_action"},
                                             {"torso", "/torso_controller/follow_joint_trajectory_action"},
                                             {"head", "/head_controller/follow_joint_trajectory_action"}};
  std::map<std::string, std::string> hands{{"rhand", "/rhand/set_hand_width"}, {"lhand", "/lhand/set_hand_width"}};
  std::string joint_states = "/joint_states";
  double connect_timeout_s = 5.0;  // for the master, each action server and the first joint states
  // Joint states older than this are not the robot's state: no angle is claimed from them, and a
  // goal running while none newer arrives is a fault (the controller frozen). hrpsys publishes
  // them at 100-500 Hz.
  double stale_after_s = 0.5;
};

// The ROS error code of a cancelled goal (a stop): not one of the simulator's JSON-RPC codes.
inline constexpr int kStopped = -32012;

// The ROS controller, made by the ROS module (loaded on this first call; execution/src/ros/ros_module.h):
// what the front ends call, so that a command that never speaks ROS does not load ROS 1.
std::unique_ptr<Controller> connectRosController(const geometry::RobotModel& robot,
                                                 const RosControllerOptions& options = {});

class RosController : public Controller {
 public:
  // Connects to the master of ROS_MASTER_URI (ROS_IP / ROS_HOSTNAME as set), every action server
  // and /joint_states; throws ControllerError kConnection naming what is missing.
  RosController(const geometry::RobotModel& robot, const RosControllerOptions& options = {});
  ~RosController() override;

  void setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) override;
  void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                     const std::vector<double>& tms) override;
  void waitInterpolationOfGroup(const std::string& group) override;
  void clearOfGroup(const std::string& group, double tm) override;
  void setHandWidth(const std::string& hand, double width, double tm) override;
  void servoOn() override;
  void servoOff() override;
  void goInitial(double tm) override;
  void goOffPose(double tm) override;
  Eigen::VectorXd jointAngles() override;
  bool isEmpty() override;
  ControllerStatus status() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::execution

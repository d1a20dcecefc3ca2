#pragma once
// The execution interface, shaped like the HiroNX controller's sequencer (hrpsys SequencePlayer)
// with its hand and servo services: commands per joint group (torso, head, rarm, larm), radians
// and seconds. Implementations: a dry run that validates and keeps a state, and the client of the
// simulated controller hironx-sim.

#include <Eigen/Core>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/pose.h"

namespace cellplan::execution {

// A command the controller refused or could not carry out. The code follows the simulator's
// JSON-RPC error codes. Its message is a string of its own, not std::runtime_error's reference-
// counted one: errors are handed between hironx-sim's threads, and copies that share a count
// updated inside libstdc++ are races to ThreadSanitizer, which cannot see that synchronisation.
class ControllerError : public std::exception {
 public:
  ControllerError(int code, std::string what) : what_(std::move(what)), code_(code) {}
  const char* what() const noexcept override { return what_.c_str(); }
  int code() const { return code_; }

  static constexpr int kLimit = -32001;  // a position or velocity limit would be broken
  static constexpr int kServoOff = -32002;
  static constexpr int kServoAlarm = -32003;
  static constexpr int kBusy = -32004;        // another client holds control
  static constexpr int kConnection = -32005;  // the controller went away
  static constexpr int kCollision = -32006;
  static constexpr int kUnsupported = -32007;  // the controller cannot run the motion as planned
  static constexpr int kDrop = -32013;         // a hand lets go of the object where nothing holds it up
  static constexpr int kGap = -32014;          // a step does not start where the one before it ended

 private:
  std::string what_;
  int code_;
};

// What the controller says of its servos: commands move the robot only when they are on and no
// alarm is raised (servoOn resets a cleared alarm).
struct ControllerStatus {
  bool servo_on = true;
  bool alarm = false;
};

// The object a plan handles as the controller observed it after the motion it executed: the
// outcome measured, not computed from the plan.
struct ObservedObject {
  std::string name;
  geometry::Pose pose = geometry::Pose::Identity();  // in the robot's WAIST frame
  std::vector<std::string> held_by;                  // arms whose hands hold it
  std::string resting_on;                            // the support surface it rests on; empty: none
  std::string observer;                              // who measured it ("hironx-sim")
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Move a group to angles in tm seconds.
  virtual void setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) = 0;
  // A sequence: tms[i] is the duration of the segment ending at angles[i].
  virtual void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                             const std::vector<double>& tms) = 0;
  // Several groups on one time line: each group's points (angles[g][k]) under the shared durations,
  // all started at once (what a closed chain of both arms needs). The default sends one group after
  // the other, for a controller that has no such command: its groups may start a little apart.
  virtual void setJointAnglesSequenceOfGroups(const std::vector<std::string>& groups,
                                              const std::vector<std::vector<Eigen::VectorXd>>& angles,
                                              const std::vector<double>& tms) {
    for (std::size_t g = 0; g < groups.size(); ++g) setJointAnglesSequenceOfGroup(groups[g], angles[g], tms);
  }
  // Whether setJointAnglesSequenceOfGroups starts its groups at one instant (a controller that
  // overrides it with one command of its own); the executor runs no closed chain on one that does not.
  virtual bool startsGroupsTogether() const { return false; }
  virtual void waitInterpolationOfGroup(const std::string& group) = 0;
  virtual void clearOfGroup(const std::string& group, double tm) = 0;               // stop the group's motion
  virtual void setHandWidth(const std::string& hand, double width, double tm) = 0;  // hand: rhand, lhand; m
  virtual void servoOn() = 0;
  virtual void servoOff() = 0;
  virtual void goInitial(double tm) = 0;
  virtual void goOffPose(double tm) = 0;
  virtual Eigen::VectorXd jointAngles() = 0;  // the full configuration, robot's variable order
  virtual bool isEmpty() = 0;                 // no motion queued in any group
  virtual ControllerStatus status() = 0;
  // The handled object where the controller observed it; nullopt when it cannot observe objects
  // (a real HiroNX's controller, ROS, a .pos file): then the outcome is not measured.
  virtual std::optional<ObservedObject> observedObject() { return std::nullopt; }
};

}  // namespace cellplan::execution

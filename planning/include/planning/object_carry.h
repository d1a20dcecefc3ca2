#pragma once
// Where the object is as a plan runs: resting until a hand closes on it (a grasp step), then
// carried by that hand with the grasp's fixed TCP-to-object transform, handed to the other hand
// when the holder lets go (release) after a hand-over step closed the other hand on it (kept by
// the holder when the other hand is the one that lets go), and resting again where it was let go.
// Both hands may take it at once (a grasp step of "both") and let go of it at once (a release of
// "both"): carried in between by both, on a closed chain. What the report draws and the console
// animates.

#include <optional>
#include <string>

#include "geometry/kinematics.h"
#include "geometry/robot_model.h"
#include "planning/plan.h"

namespace cellplan::planning {

class ObjectCarry {
 public:
  ObjectCarry(const geometry::RobotModel& robot, const geometry::Pose& initial);

  // The object's pose with the robot at q during the current step.
  const geometry::Pose& at(const Eigen::VectorXd& q);
  // After a step has run (its last configuration reached): who holds the object from now on.
  void finish(const PlanStep& step);

  const geometry::Pose& pose() const { return object_; }
  const std::optional<std::string>& holder() const { return holder_; }
  // The other hand on it too (a hand-over under way, or a two-hand carry), if any.
  const std::optional<std::string>& secondHand() const { return second_; }

 private:
  geometry::Pose tcp(const Eigen::VectorXd& q, const std::string& arm);

  const geometry::RobotModel& robot_;
  geometry::KinematicsData kinematics_;
  geometry::Pose object_, T_tcp_object_ = geometry::Pose::Identity();
  std::optional<std::string> holder_, second_;
};

}  // namespace cellplan::planning

#pragma once
// A controller that validates every command as the real one would (known group, sizes, position
// and velocity limits, servo on) and reaches each target at once: to check a plan end to end
// without a robot. Each command can be logged.

#include <functional>
#include <string>

#include "execution/controller.h"
#include "geometry/robot_model.h"

namespace cellplan::execution {

class DryRunController : public Controller {
 public:
  // start: the configuration it begins in; log: called with one line per command (may be empty).
  DryRunController(const geometry::RobotModel& robot, Eigen::VectorXd start,
                   std::function<void(const std::string&)> log = {});

  void setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) override;
  void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                     const std::vector<double>& tms) override;
  // Nothing moves: each group runs its commands at once, as if all had started together.
  bool startsGroupsTogether() const override { return true; }
  void waitInterpolationOfGroup(const std::string& group) override;
  void clearOfGroup(const std::string& group, double tm) override;
  void setHandWidth(const std::string& hand, double width, double tm) override;
  void servoOn() override;
  void servoOff() override;
  void goInitial(double tm) override;
  void goOffPose(double tm) override;
  Eigen::VectorXd jointAngles() override { return q_; }
  bool isEmpty() override { return true; }
  ControllerStatus status() override { return {servo_, false}; }
  double motionTime() const { return motion_time_; }  // sum of commanded durations

 private:
  const geometry::JointGroup& group(const std::string& name) const;
  // Checks the move of group g to angles in tm s from where it is, as the controller would; throws ControllerError.
  void checkMove(const geometry::JointGroup& g, const Eigen::VectorXd& angles, double tm) const;
  void moveGroupTo(const geometry::JointGroup& g, const Eigen::VectorXd& angles, double tm);
  void goTo(const Eigen::VectorXd& q, double tm, const std::string& what);

  const geometry::RobotModel& robot_;
  std::function<void(const std::string&)> log_;
  Eigen::VectorXd q_;
  bool servo_ = true;
  double motion_time_ = 0.0;
};

}  // namespace cellplan::execution

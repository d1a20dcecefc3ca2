#include "execution/dry_run_controller.h"

#include <cmath>
#include <sstream>

#include "execution/command_check.h"
#include "geometry/errors.h"

namespace cellplan::execution {

DryRunController::DryRunController(const geometry::RobotModel& robot, Eigen::VectorXd start,
                                   std::function<void(const std::string&)> log)
    : robot_(robot), log_(std::move(log)), q_(std::move(start)) {
  if (q_.size() != robot.variableCount()) throw std::invalid_argument("dry run: start configuration of the wrong size");
}

const geometry::JointGroup& DryRunController::group(const std::string& name) const {
  if (const auto* g = robot_.findGroup(name)) return *g;
  throw ControllerError(kInvalidParams, "unknown joint group '" + name + "'");
}

void DryRunController::checkMove(const geometry::JointGroup& g, const Eigen::VectorXd& angles, double tm) const {
  if (!servo_) throw ControllerError(ControllerError::kServoOff, "servo is off");
  checkGroupPoint(robot_, g, geometry::groupValues(g, q_), angles, tm, 0);
}

void DryRunController::moveGroupTo(const geometry::JointGroup& g, const Eigen::VectorXd& angles, double tm) {
  checkMove(g, angles, tm);
  geometry::setGroupValues(g, angles, q_);
}

void DryRunController::setJointAnglesOfGroup(const std::string& name, const Eigen::VectorXd& angles, double tm) {
  moveGroupTo(group(name), angles, tm);
  motion_time_ += tm;
  if (log_) log_("setJointAnglesOfGroup " + name + " in " + std::to_string(tm) + " s");
}

void DryRunController::setJointAnglesSequenceOfGroup(const std::string& name,
                                                     const std::vector<Eigen::VectorXd>& angles,
                                                     const std::vector<double>& tms) {
  const auto& g = group(name);
  if (angles.size() != tms.size() || angles.empty())
    throw ControllerError(kInvalidParams, "sequence: angles and times differ in count");
  // Validate the whole sequence before anything moves, as the controller does.
  const Eigen::VectorXd start = q_;
  double total = 0.0;
  try {
    for (std::size_t k = 0; k < angles.size(); ++k) moveGroupTo(g, angles[k], tms[k]), total += tms[k];
  } catch (...) {
    q_ = start;
    throw;
  }
  motion_time_ += total;
  if (log_)
    log_("setJointAnglesSequenceOfGroup " + name + ": " + std::to_string(angles.size()) + " points, " +
         std::to_string(total) + " s");
}

void DryRunController::waitInterpolationOfGroup(const std::string& name) { group(name); }

void DryRunController::clearOfGroup(const std::string& name, double) {
  group(name);
  if (log_) log_("clearOfGroup " + name);
}

void DryRunController::setHandWidth(const std::string& hand, double width, double tm) {
  const auto& g = group(hand);
  moveGroupTo(g, Eigen::VectorXd::Constant(static_cast<Eigen::Index>(g.variables.size()), 0.5 * width), tm);
  if (log_) log_("setHandWidth " + hand + " " + std::to_string(width * 1000) + " mm in " + std::to_string(tm) + " s");
}

void DryRunController::servoOn() { servo_ = true; }
void DryRunController::servoOff() { servo_ = false; }

void DryRunController::goTo(const Eigen::VectorXd& q, double tm, const std::string& what) {
  // Every group is checked before any moves: a refused arm must not leave the torso turned.
  const char* const groups[] = {"torso", "head", "rarm", "larm"};
  for (const char* name : groups) checkMove(group(name), geometry::groupValues(group(name), q), tm);
  for (const char* name : groups) moveGroupTo(group(name), geometry::groupValues(group(name), q), tm);
  motion_time_ += tm;
  if (log_) log_(what);
}

void DryRunController::goInitial(double tm) { goTo(robot_.namedPose("initial"), tm, "goInitial"); }
void DryRunController::goOffPose(double tm) { goTo(robot_.namedPose("off"), tm, "goOffPose"); }

}  // namespace cellplan::execution

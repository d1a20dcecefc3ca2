#include "planning/object_carry.h"

namespace cellplan::planning {

ObjectCarry::ObjectCarry(const geometry::RobotModel& robot, const geometry::Pose& initial)
    : robot_(robot), kinematics_(robot), object_(initial) {}

geometry::Pose ObjectCarry::tcp(const Eigen::VectorXd& q, const std::string& arm) {
  geometry::forwardKinematics(robot_, q, kinematics_);
  return kinematics_.linkPose(robot_.armNamed(arm).tcp);
}

const geometry::Pose& ObjectCarry::at(const Eigen::VectorXd& q) {
  if (holder_) object_ = tcp(q, *holder_) * T_tcp_object_;
  return object_;
}

void ObjectCarry::finish(const PlanStep& step) {
  const Eigen::VectorXd& last = step.path.back();
  if (step.kind == StepKind::kGrasp && step.arm == "both") {  // both hands close on it at once
    holder_ = robot_.arms().front().name;
    second_ = robot_.arms().back().name;
    T_tcp_object_ = tcp(last, *holder_).inverse() * object_;
  } else if (step.kind == StepKind::kRelease && step.arm == "both" && holder_) {  // both let go at once
    object_ = tcp(last, *holder_) * T_tcp_object_;
    holder_.reset();
    second_.reset();
  } else if (step.kind == StepKind::kGrasp) {
    holder_ = step.arm;
    T_tcp_object_ = tcp(last, *holder_).inverse() * object_;
  } else if (step.kind == StepKind::kHandover && holder_) {
    for (const auto& a : robot_.arms())
      if (a.name != *holder_) second_ = a.name;
  } else if (step.kind == StepKind::kRelease && second_ && step.arm == *second_) {
    second_.reset();  // the second hand lets go; the first keeps it
  } else if (step.kind == StepKind::kRelease && holder_) {
    object_ = tcp(last, *holder_) * T_tcp_object_;
    holder_ = second_;
    second_.reset();
    if (holder_) T_tcp_object_ = tcp(last, *holder_).inverse() * object_;
  }
}

}  // namespace cellplan::planning

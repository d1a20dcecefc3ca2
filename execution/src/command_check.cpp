#include "execution/command_check.h"

#include <cmath>
#include <sstream>

namespace cellplan::execution {

void checkGroupPoint(const geometry::RobotModel& robot, const geometry::JointGroup& group, const Eigen::VectorXd& from,
                     const Eigen::VectorXd& to, double tm, std::size_t point) {
  if (to.size() != static_cast<Eigen::Index>(group.variables.size()) || !to.allFinite() || !(tm > 0.0)) {
    throw ControllerError(kInvalidParams, group.name + ": point " + std::to_string(point) + " needs " +
                                              std::to_string(group.variables.size()) +
                                              " finite angles and a positive time");
  }
  for (std::size_t i = 0; i < group.variables.size(); ++i) {
    const int v = group.variables[i];
    const double x = to[static_cast<Eigen::Index>(i)];
    std::ostringstream why;
    if (x < robot.lowerLimits()[v] - 1e-9 || x > robot.upperLimits()[v] + 1e-9) {
      why << robot.variableName(v) << " = " << x << " outside [" << robot.lowerLimits()[v] << ", "
          << robot.upperLimits()[v] << "] at point " << point;
      throw ControllerError(ControllerError::kLimit, why.str());
    }
    const double speed = std::abs(x - from[static_cast<Eigen::Index>(i)]) / tm;
    if (speed > robot.velocityLimits()[v] * (1 + 1e-6)) {
      why << robot.variableName(v) << " at " << speed << " rad/s over its limit " << robot.velocityLimits()[v]
          << " at point " << point;
      throw ControllerError(ControllerError::kLimit, why.str());
    }
  }
}

}  // namespace cellplan::execution

#pragma once
// What every controller refuses before anything moves: one point of a group command that has the
// wrong size, is not finite, leaves the joint limits, or moves a joint faster than its velocity
// limit (the mean speed over the segment; the controller interpolates smoothly through points).

#include <Eigen/Core>

#include "execution/controller.h"
#include "geometry/robot_model.h"

namespace cellplan::execution {

constexpr int kInvalidParams = -32602;  // JSON-RPC's code, used for malformed commands everywhere

// from: where the group is when this point's segment starts. Throws ControllerError.
void checkGroupPoint(const geometry::RobotModel& robot, const geometry::JointGroup& group, const Eigen::VectorXd& from,
                     const Eigen::VectorXd& to, double tm, std::size_t point);

}  // namespace cellplan::execution

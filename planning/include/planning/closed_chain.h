#pragma once
// The closed chain of a two-hand carry: while both hands hold one object, the pose of one hand's
// TCP relative to the other's stays what the two grasps make it. How far a configuration is from
// that, and the limits a motion keeps to (checked by the planner, the motion check before
// anything moves, and hironx-sim along the commanded motion).

#include <Eigen/Core>
#include <numbers>

#include "geometry/kinematics.h"
#include "geometry/pose.h"
#include "geometry/robot_model.h"

namespace cellplan::planning {

// What a carry with both hands may strain the object by: 1 mm and 0.5 degree between the hands.
inline constexpr double kChainPositionLimit = 1e-3;                         // m
inline constexpr double kChainAngleLimit = 0.5 * std::numbers::pi / 180.0;  // rad

struct ChainError {
  double position = 0.0;  // m
  double angle = 0.0;     // rad
  bool within(double position_limit = kChainPositionLimit, double angle_limit = kChainAngleLimit) const {
    return position <= position_limit && angle <= angle_limit;
  }
  ChainError worst(const ChainError& o) const { return {std::max(position, o.position), std::max(angle, o.angle)}; }
};

// T_tcpA_tcpB: arm b's TCP in arm a's TCP frame, with the robot at q.
geometry::Pose handsRelativePose(const geometry::RobotModel& robot, geometry::KinematicsData& data,
                                 const Eigen::VectorXd& q, const geometry::Arm& a, const geometry::Arm& b);
// The two grasps' own relative pose: what the hands keep while both hold the object.
inline geometry::Pose graspsRelativePose(const geometry::Pose& T_object_tcp_a, const geometry::Pose& T_object_tcp_b) {
  return T_object_tcp_a.inverse() * T_object_tcp_b;
}
ChainError chainError(const geometry::Pose& expected, const geometry::Pose& actual);

}  // namespace cellplan::planning

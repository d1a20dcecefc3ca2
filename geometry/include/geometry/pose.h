#pragma once
// Rigid transforms. Names carry their frames: T_a_b maps coordinates in frame b to frame a.

#include <Eigen/Geometry>

namespace cellplan::geometry {

using Pose = Eigen::Isometry3d;

// URDF convention: fixed-axis roll (x), pitch (y), yaw (z), i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy);
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);
Pose poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

// Angle of the rotation that takes a to b, in [0, pi].
double rotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace cellplan::geometry

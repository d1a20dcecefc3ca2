#pragma once
// Forward kinematics over a shared RobotModel, with the link poses kept in a per-caller workspace.

#include <Eigen/Core>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::geometry {

// Scratch space of one forward-kinematics computation; one per thread.
class KinematicsData {
 public:
  explicit KinematicsData(const RobotModel& model);
  // Pose of a link in the root (WAIST) frame after the last forwardKinematics() call.
  const Pose& linkPose(LinkId link) const { return T_root_link_[link.index()]; }
  const std::vector<Pose>& linkPoses() const { return T_root_link_; }

 private:
  friend void forwardKinematics(const RobotModel&, const Eigen::VectorXd&, KinematicsData&);
  std::vector<Pose> T_root_link_;
};

// Value of a joint in configuration q (mimic joints follow their source; fixed joints are 0).
double jointValue(const RobotModel& model, const Joint& joint, const Eigen::VectorXd& q);

// Motion of one joint: the transform from the joint frame to the child link frame.
Pose jointMotion(const Joint& joint, double value);

// Poses of every link in the root frame.
void forwardKinematics(const RobotModel& model, const Eigen::VectorXd& q, KinematicsData& data);

// Pose of an arm's TCP in the root frame, walking only that arm's chain.
Pose tcpPose(const RobotModel& model, const Arm& arm, const Eigen::VectorXd& q);

// Pose of a link in the root frame, walking only the chain to it.
Pose linkPose(const RobotModel& model, LinkId link, const Eigen::VectorXd& q);

}  // namespace cellplan::geometry

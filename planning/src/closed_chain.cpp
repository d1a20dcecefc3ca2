#include "planning/closed_chain.h"

namespace cellplan::planning {

geometry::Pose handsRelativePose(const geometry::RobotModel& robot, geometry::KinematicsData& data,
                                 const Eigen::VectorXd& q, const geometry::Arm& a, const geometry::Arm& b) {
  geometry::forwardKinematics(robot, q, data);
  return data.linkPose(a.tcp).inverse() * data.linkPose(b.tcp);
}

ChainError chainError(const geometry::Pose& expected, const geometry::Pose& actual) {
  return {(actual.translation() - expected.translation()).norm(),
          geometry::rotationDistance(expected.linear(), actual.linear())};
}

}  // namespace cellplan::planning

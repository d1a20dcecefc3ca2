#include "geometry/kinematics.h"

#include "geometry/errors.h"

namespace cellplan::geometry {
namespace {

void requireSize(const RobotModel& model, const Eigen::VectorXd& q) {
  if (q.size() != model.variableCount()) {
    throw std::invalid_argument("configuration of robot '" + model.name() + "' needs " +
                                std::to_string(model.variableCount()) + " values, got " + std::to_string(q.size()));
  }
}

Pose step(const RobotModel& model, const Joint& joint, const Eigen::VectorXd& q) {
  if (!joint.moves()) return joint.T_parent_joint;
  return joint.T_parent_joint * jointMotion(joint, jointValue(model, joint, q));
}

}  // namespace

KinematicsData::KinematicsData(const RobotModel& model) : T_root_link_(model.links().size(), Pose::Identity()) {}

double jointValue(const RobotModel& model, const Joint& joint, const Eigen::VectorXd& q) {
  if (joint.variable) return q[*joint.variable];
  if (joint.mimic) {
    const Joint& source = model.joint(joint.mimic->source);
    return joint.mimic->multiplier * q[*source.variable] + joint.mimic->offset;
  }
  return 0.0;
}

Pose jointMotion(const Joint& joint, double value) {
  Pose T = Pose::Identity();
  if (joint.type == JointType::kPrismatic) {
    T.translation() = joint.axis * value;
  } else if (joint.type != JointType::kFixed) {
    T.linear() = Eigen::AngleAxisd(value, joint.axis).toRotationMatrix();
  }
  return T;
}

void forwardKinematics(const RobotModel& model, const Eigen::VectorXd& q, KinematicsData& data) {
  requireSize(model, q);
  data.T_root_link_[model.root().index()].setIdentity();
  for (JointId id : model.treeOrder()) {
    const Joint& joint = model.joint(id);
    data.T_root_link_[joint.child.index()] = data.T_root_link_[joint.parent.index()] * step(model, joint, q);
  }
}

Pose tcpPose(const RobotModel& model, const Arm& arm, const Eigen::VectorXd& q) {
  requireSize(model, q);
  Pose T = Pose::Identity();
  for (JointId id : arm.chain) T = T * step(model, model.joint(id), q);
  return T;
}

Pose linkPose(const RobotModel& model, LinkId link, const Eigen::VectorXd& q) {
  requireSize(model, q);
  Pose T = Pose::Identity();
  for (auto j = model.link(link).parent_joint; j; j = model.link(model.joint(*j).parent).parent_joint) {
    T = step(model, model.joint(*j), q) * T;
  }
  return T;
}

}  // namespace cellplan::geometry

#include "geometry/motion_bound.h"

#include <algorithm>
#include <cmath>

namespace cellplan::geometry {
namespace {

// The value range of a joint's motion (a mimic joint's from its source's limits).
double longestTravel(const RobotModel& robot, const Joint& joint) {
  double lo = joint.limits.lower, hi = joint.limits.upper;
  if (joint.mimic) {
    const Joint& source = robot.joint(joint.mimic->source);
    lo = joint.mimic->multiplier * source.limits.lower + joint.mimic->offset;
    hi = joint.mimic->multiplier * source.limits.upper + joint.mimic->offset;
  }
  return std::max(std::abs(lo), std::abs(hi));
}

}  // namespace

double reachFromOrigin(const PlacedShape& shape) {
  const auto [centre, radius] = boundingSphere(shape.geometry);
  return (shape.pose * centre).norm() + radius;
}

MotionBound::MotionBound(const RobotModel& robot) : chains_(robot.links().size()), variables_(robot.variableCount()) {
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    // Up from the link to the root, adding each joint's offset to the reach of those above it.
    std::vector<ChainJoint> chain;
    double below = 0.0;  // m from the current joint's origin to the link's, at most
    for (std::optional<JointId> j = robot.links()[l].parent_joint; j;) {
      const Joint& joint = robot.joint(*j);
      if (joint.moves()) {
        const int variable = joint.variable ? *joint.variable : *robot.joint(joint.mimic->source).variable;
        const double multiplier = joint.mimic ? std::abs(joint.mimic->multiplier) : 1.0;
        chain.push_back({*j, variable, multiplier, joint.type != JointType::kPrismatic, below});
      }
      if (joint.type == JointType::kPrismatic) below += longestTravel(robot, joint);
      below += joint.T_parent_joint.translation().norm();
      j = robot.link(joint.parent).parent_joint;
    }
    std::reverse(chain.begin(), chain.end());
    chains_[l] = std::move(chain);
  }
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const LinkId link(static_cast<std::uint32_t>(l));
    for (const auto& shape : robot.link(link).collision)
      shape_weights_.push_back(weights(link, reachFromOrigin(shape)));
  }
}

template <class Add>
void MotionBound::forEachWeight(LinkId link, double radius, const std::vector<ChainJoint>* common, Add&& add) const {
  const auto& chain = chains_[link.index()];
  for (std::size_t k = 0; k < chain.size(); ++k) {
    // The chains from the root share a prefix: a joint in the other's chain at the same place.
    if (common && k < common->size() && (*common)[k].joint == chain[k].joint) continue;
    const ChainJoint& c = chain[k];
    add(c.variable, c.multiplier * (c.revolute ? c.reach + radius : 1.0));
  }
}

Eigen::VectorXd MotionBound::weights(LinkId link, double radius) const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(variables_);
  forEachWeight(link, radius, nullptr, [&](int v, double x) { w[v] += x; });
  return w;
}

Eigen::VectorXd MotionBound::relativeWeights(LinkId a, double radius_a, LinkId b, double radius_b) const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(variables_);
  forEachWeight(a, radius_a, &chains_[b.index()], [&](int v, double x) { w[v] += x; });
  forEachWeight(b, radius_b, &chains_[a.index()], [&](int v, double x) { w[v] += x; });
  return w;
}

double MotionBound::travel(LinkId link, double radius, const Eigen::VectorXd& dq) const {
  double t = 0.0;
  forEachWeight(link, radius, nullptr, [&](int v, double x) { t += x * dq[v]; });
  return t;
}

double MotionBound::relativeTravel(LinkId a, double radius_a, LinkId b, double radius_b,
                                   const Eigen::VectorXd& dq) const {
  double t = 0.0;
  forEachWeight(a, radius_a, &chains_[b.index()], [&](int v, double x) { t += x * dq[v]; });
  forEachWeight(b, radius_b, &chains_[a.index()], [&](int v, double x) { t += x * dq[v]; });
  return t;
}

double MotionBound::fastestPoint(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  const Eigen::VectorXd dq = (b - a).cwiseAbs();
  double fastest = 0.0;
  for (const auto& w : shape_weights_) fastest = std::max(fastest, w.dot(dq));
  return fastest;
}

}  // namespace cellplan::geometry

#pragma once
// How far a point of the robot can move while the joints move along a straight joint-space
// segment: the bound on which exact path checking rests (Schwarzer, Saha and Latombe, "Exact
// collision checking of robot paths", 2002; the original SBL's). As joint j turns by dq_j, a
// point moves at most |dq_j| times its distance from j's axis, and that distance is at most the
// lengths of the links between j and the point's link (each prismatic joint on the way at its
// longest) plus the point's distance from its link's origin. Summed over the joints: a bound
// that holds at every configuration, so it holds over every segment, its pieces adding up.
//
// The weights below are that bound per configuration variable: a point within `radius` of the
// link's origin moves at most weights.dot(|b - a|) from a to b.

#include <Eigen/Core>
#include <vector>

#include "geometry/ids.h"
#include "geometry/robot_model.h"

namespace cellplan::geometry {

class MotionBound {
 public:
  explicit MotionBound(const RobotModel& robot);

  // Of a point within `radius` of the link's origin, in the root frame.
  Eigen::VectorXd weights(LinkId link, double radius) const;
  // Of a point of link a relative to a point of link b: the joints that move both alike (their
  // common chain from the root) change no distance between them and are left out.
  Eigen::VectorXd relativeWeights(LinkId a, double radius_a, LinkId b, double radius_b) const;
  // weights(link, radius).dot(dq) and relativeWeights(...).dot(dq), dq = |b - a|, without making
  // the weights: what a segment check asks for every pair it checks.
  double travel(LinkId link, double radius, const Eigen::VectorXd& dq) const;
  double relativeTravel(LinkId a, double radius_a, LinkId b, double radius_b, const Eigen::VectorXd& dq) const;
  // The fastest point of the robot's collision shapes between a and b (m): what a step of a
  // sampled check is stated in.
  double fastestPoint(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;

 private:
  struct ChainJoint {
    JointId joint;
    int variable;       // the configuration variable that drives it (a mimic joint's source's)
    double multiplier;  // |dq_joint| = multiplier |dq_variable|
    bool revolute;      // revolute or continuous; else prismatic
    double reach;       // m: at most this from the joint's axis to the link's origin
  };
  // The moving joints from the root to each link, root first.
  std::vector<std::vector<ChainJoint>> chains_;
  // Calls add(variable, weight) for each joint of link's chain but those it shares with `common`.
  template <class Add>
  void forEachWeight(LinkId link, double radius, const std::vector<ChainJoint>* common, Add&& add) const;
  std::vector<Eigen::VectorXd> shape_weights_;  // of each collision shape of the robot
  int variables_ = 0;
};

// The radius of a shape's bounding sphere about the origin of the frame it is placed in.
double reachFromOrigin(const PlacedShape& shape);

}  // namespace cellplan::geometry

#pragma once
// A straight joint-space segment proved free of collision, not sampled: the check every motion
// passes on its way to a robot, and every edge of the planner.
//
// The method is exact path checking (Schwarzer, Saha and Latombe 2002, the check of the original
// SBL; HPP's continuous validation is of the same kind). For each pair of bodies that may collide
// (self pairs, robot and cell, robot and object, object and cell), a lower bound on their
// distance at the segment's ends (FCL's distance, or the distance of their bounding boxes where
// that already suffices) is set against an upper bound on how far a point of one can move
// relative to the other over the segment (motion_bound.h). When the clearances at the two ends
// add up to more than that travel, no configuration in between can bring the pair into contact;
// otherwise the segment is cut in two at its middle, whose clearance is measured, and each half
// asked again. A pair whose clearance is never positive enough (bodies that touch, within FCL's
// tolerance) is taken as free once its pieces are `unproved_step` of relative travel long with
// free ends: the one place a sample stands in for a proof, counted in `unproved`, stated in
// millimetres of the fastest point, never in radians.

#include <Eigen/Core>
#include <vector>

#include "geometry/collision_world.h"

namespace cellplan::geometry {

struct SegmentCheckOptions {
  double unproved_step = 1e-4;    // m of relative travel at which an unprovable pair is sampled
  double distance_margin = 1e-5;  // m taken off every FCL distance: its solvers' tolerance
};

struct SegmentCheck {
  bool free = true;
  CollidingPair pair;        // when not free: the first pair found in collision
  double at = 0.0;           // when not free: where along the segment (0 at a, 1 at b)
  int configurations = 0;    // placed (forward kinematics)
  int distance_queries = 0;  // FCL distance computations
  int unproved = 0;          // pieces taken at unproved_step, not proved
  double fastest = 0.0;      // m: the bound on the fastest point's travel (robot and held objects)
};

// The motion from a to b, every variable moving linearly, against the objects as the discrete
// check sees them (checkCollision), the request's self and environment flags honoured.
SegmentCheck checkSegment(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& a,
                          const Eigen::VectorXd& b, const std::vector<MovableObject>& objects = {},
                          const CollisionRequest& request = {}, const SegmentCheckOptions& options = {});

// The bound on how far any point of the robot or of a held object moves from a to b (m): what a
// sampled check's step is stated in.
double fastestPoint(const CollisionWorld& world, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                    const std::vector<MovableObject>& objects = {});

}  // namespace cellplan::geometry

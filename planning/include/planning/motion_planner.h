#pragma once
// Collision-free joint-space paths between two configurations, as MPK did for the paper: the
// straight line first; when it collides, a bi-directional lazy planner (OMPL's SBL, with our own
// projection), then shortcutting. The joints that do not move, the objects (held or resting) and
// the cell are all in the collision world. Every segment of a returned path is proved free of
// collision (geometry/segment_check.h) and its waypoints within the joint limits.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "geometry/collision_world.h"

namespace cellplan::planning {

struct MotionRequest {
  std::vector<int> variables;                    // the configuration variables that move
  std::vector<geometry::MovableObject> objects;  // held by a hand, or resting where they are
  double resolution = 0.01;                      // rad: the largest joint step of SBL's lazy state checks
  int iterations = 1500;    // the sampling planner's budget, counted (the same seed, the same path)
  double time_limit = 1.0;  // s: a cap on it
  std::uint64_t seed = 1;   // every random draw of the planner and the shortcutter comes from it
};

enum class MotionStatus { kStraightLine, kPlanned, kStartInCollision, kGoalInCollision, kOutsideLimits, kTimeout };
std::string_view toString(MotionStatus status);

struct MotionResult {
  MotionStatus status = MotionStatus::kTimeout;
  std::vector<Eigen::VectorXd> path;  // full configurations, start to goal; empty when none
  int collision_checks = 0;
  double seconds = 0.0;
  bool found() const { return status == MotionStatus::kStraightLine || status == MotionStatus::kPlanned; }
};

// One edge planner of the manipulation graph (OMPL's planner interface in small).
class MotionPlanner {
 public:
  virtual ~MotionPlanner() = default;
  virtual MotionResult plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                            const MotionRequest& request) = 0;
};

// Straight line, then SBL and shortcutting. Not thread-safe: one per thread (each keeps its own
// collision workspace), all sharing the world.
class SblMotionPlanner : public MotionPlanner {
 public:
  explicit SblMotionPlanner(const geometry::CollisionWorld& world);
  ~SblMotionPlanner() override;
  MotionResult plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const MotionRequest& request) override;

 private:
  const geometry::CollisionWorld& world_;
  geometry::CollisionData data_;
};

// True when the straight joint-space segment a -> b is proved free (geometry::checkSegment);
// `checks` counts the configurations it placed.
bool straightLineFree(const geometry::CollisionWorld& world, geometry::CollisionData& data, const Eigen::VectorXd& a,
                      const Eigen::VectorXd& b, const MotionRequest& request, int& checks);

}  // namespace cellplan::planning

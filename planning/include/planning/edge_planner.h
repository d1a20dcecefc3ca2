#pragma once
// Planning the motions of a manipulation graph's edges. The planner searches the graph on
// estimated motion times and asks an EdgePlanner for the real motion of the edges its path takes;
// a new kind of edge (a two-handed carry on a closed chain) comes with its own EdgePlanner.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "geometry/collision_world.h"
#include "planning/hand_model.h"
#include "planning/leg_objects.h"
#include "planning/manipulation_graph.h"
#include "planning/motion_planner.h"
#include "planning/object_model.h"

namespace cellplan::planning {

// The search's estimate of a motion's time: its largest joint travel at a speed every HiroNX joint
// keeps (the slowest arm joint, with margin). Estimates and planned paths are timed the same way.
inline constexpr double kEstimateSpeed = 0.5;     // rad/s
inline constexpr double kHandAction = 0.5;        // s to open or close a hand
inline constexpr double kCarryClearance = 0.002;  // m a carried object keeps from the cell
double motionSeconds(const std::vector<Eigen::VectorXd>& path);
// An edge's estimated time from its legs' ends (straight lines), hand actions included.
double estimateSeconds(const Edge& edge);
// A leg's time along a path: its motion, and the hand's action if it is one.
double legSeconds(const Leg& leg, const std::vector<Eigen::VectorXd>& path);

class EdgePlanner {
 public:
  virtual ~EdgePlanner() = default;
  // Plans every leg of the edge within time_limit seconds, from the seed: sets edge.paths, its
  // status and its seconds (from the planned paths). True when every leg has a motion.
  virtual bool plan(const ManipulationGraph& graph, Edge& edge, std::uint64_t seed, double time_limit) = 0;
  virtual int collisionChecks() const = 0;
};

// Straight line, then SBL and shortcutting, for each leg; only the arms (and the chest) whose
// joints differ between a leg's ends move, the other arm keeps still as an operator expects.
class MotionEdgePlanner final : public EdgePlanner {
 public:
  MotionEdgePlanner(const geometry::CollisionWorld& world, const ObjectModel& object, double resolution,
                    double edge_time_limit);
  bool plan(const ManipulationGraph& graph, Edge& edge, std::uint64_t seed, double time_limit) override;
  int collisionChecks() const override { return checks_; }

 private:
  std::vector<int> movingVariables(const Leg& leg) const;

  const geometry::CollisionWorld& world_;
  LegObjects objects_;
  std::vector<std::vector<int>> arm_variables_;  // per arm: its own joints
  std::vector<int> chest_variables_;
  double resolution_, edge_time_limit_;
  SblMotionPlanner motion_;
  geometry::CollisionData data_;
  int checks_ = 0;
};

}  // namespace cellplan::planning

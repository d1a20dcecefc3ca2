#pragma once
// The edge planner of two-hand carries (EdgeKind::kBimanualCarry): both hands hold the object, so
// the chest and both arms move on the closed chain that keeps one hand's pose relative to the
// other's (closed_chain.h). The lift and the lowering follow the object's straight path by the IK
// of both arms, step by step; the carry between them is planned by OMPL's constrained planning
// (a projected state space over the chest and both arms, the 6-D relative pose of the two TCPs
// its constraint, RRT-Connect on it). Every path is then refined until the straight joint-space
// segments between its points, which the robot executes, keep the chain within a tenth of the
// limits, and checked for collision along them. Other edges go to the planner it is given.

#include <memory>

#include "planning/edge_planner.h"

namespace cellplan::planning {

class ClosedChainEdgePlanner final : public EdgePlanner {
 public:
  ClosedChainEdgePlanner(const geometry::CollisionWorld& world, const ObjectModel& object, double resolution,
                         double edge_time_limit, EdgePlanner& others);
  ~ClosedChainEdgePlanner() override;
  bool plan(const ManipulationGraph& graph, Edge& edge, std::uint64_t seed, double time_limit) override;
  int collisionChecks() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EdgePlanner& others_;
};

}  // namespace cellplan::planning

#pragma once
// The dual-arm manipulation graph of Harada, Tsuji and Laumond (ICRA 2014), searched for the plan
// with the fewest re-grasps, then the shortest motion time.
//
// Nodes are the object held by one hand at a place: a (place, grasp, arm) the robot reaches
// collision-free (CG ∩ CP), at the initial, an intermediate or a target placement, or in the air
// held by both hands (a hand-over). Edges are transfers (same grasp, the object carried to
// another place), transits (same place, the object left resting and taken with another grasp or
// hand: one re-grasp) and hand-overs (in the air, from one hand to the other: one re-grasp).
// Every edge is a real joint-space path from the motion planner, planned lazily: the search runs
// on estimated costs, the edges of the path it finds are planned, and an edge that cannot be is
// dropped and the search run again, until a path's every edge has a motion.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "planning/grasp_planner.h"
#include "planning/placement_planner.h"
#include "planning/plan.h"

namespace cellplan::planning {

enum class PlaceKind { kInitial, kIntermediate, kTarget, kAir };
std::string_view toString(PlaceKind kind);

struct ManipulationProblem {
  const geometry::CollisionWorld* world = nullptr;  // the robot and the cell (the object not in it)
  const ObjectModel* object = nullptr;
  std::vector<Grasp> grasps;
  Placement initial;                    // where the object rests
  std::vector<Placement> targets;       // where it may go: any one will do
  std::vector<Placement> intermediates; // where it may be put down to change grasp
  std::vector<geometry::Pose> air;      // T_world_object where the hands may pass it over
  Eigen::VectorXd home;                 // where the robot starts and ends
};

enum class SearchMode {
  kFewestRegrasps,  // Dijkstra on (re-grasps, motion time): the style is chosen by cost
  kDepthFirst,      // the paper's: the first path found going deeper first, then the merge optimiser
  kExhaustive,      // every edge planned, then the fewest re-grasps by breadth-first search (a check; slow)
};

struct ManipulationOptions {
  SearchMode mode = SearchMode::kFewestRegrasps;
  std::size_t grasps_per_place = 12;  // (grasp, arm) nodes kept per place and arm, spread over the grasps
  double lift = 0.03;                 // m the object is lifted off (and lowered onto) a support
  double time_limit = 10.0;           // s for the whole query
  double edge_time_limit = 0.5;       // s of sampling-based planning per edge
  double resolution = 0.01;           // rad between collision checks along a path (the motion check's own)
  std::uint64_t seed = 1;
};

struct ManipulationStats {
  int nodes = 0, edges = 0, edges_planned = 0, edges_failed = 0, searches = 0;
  int regrasps = 0;                // of the plan returned
  int regrasps_before_merge = 0;   // depth-first mode: before the optimiser
  int collision_checks = 0;
  double seconds_nodes = 0, seconds_search = 0, seconds_edges = 0, seconds_merge = 0;
  std::vector<int> component_nodes;  // per component, in componentName order
};

struct ManipulationResult {
  bool found = false;
  std::string reason;  // why there is no plan, in words
  Plan plan;
  std::vector<std::string> path;  // the components the plan goes through (Fig. 10 of the paper)
  ManipulationStats stats;
  std::string graphviz;           // the component graph, the solution's edges highlighted
  Placement placed;  // where the plan puts the object down
};

// The ten components: {initial, intermediate, target} x {right, left, both} and the air.
std::string componentName(int component);
constexpr int kComponents = 10;

ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options = {});

}  // namespace cellplan::planning

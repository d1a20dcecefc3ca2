#pragma once
// Dual-arm manipulation planning with the manipulation graph of Harada, Tsuji and Laumond
// (ICRA 2014): the plan with the fewest re-grasps, then the shortest motion time.
//
// The graph (manipulation_graph.h) starts with the object's initial place and the target's
// candidate placements, best first, evaluated lazily in batches. Intermediate places (on every
// support surface, wherever either arm reaches) and hand-over poses (in front of the chest, where
// both hands meet) are sampled and kept in the spirit of the paper's Visibility-PRM: a sample is
// kept when it connects grasps that were not connected, or when it is seen by no kept one; they are
// added until the components the task needs are connected or a budget runs out. Every edge is a
// real joint-space path from an EdgePlanner, planned lazily: the search runs on estimated costs,
// the edges of the path it finds are planned, and an edge that cannot be is dropped and the search
// run again, until the cheapest path's every edge has a motion.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "planning/bimanual_grasps.h"
#include "planning/grasp_planner.h"
#include "planning/manipulation_graph.h"
#include "planning/placement_planner.h"
#include "planning/plan.h"

namespace cellplan::planning {

struct ManipulationProblem {
  const geometry::CollisionWorld* world = nullptr;  // the robot and the cell (the object not in it)
  const ObjectModel* object = nullptr;
  std::vector<Grasp> grasps;
  std::vector<GraspPair> grasp_pairs;  // pairs of `grasps` that both hands carry it with
  HandsRule hands;                     // how many hands may carry it, and why
  Placement initial;                   // where the object rests
  std::vector<Placement> targets;      // where it may go, best first: any one will do
  // Draws an intermediate place at random on some support surface (nullopt: the draw missed).
  std::function<std::optional<Placement>(std::mt19937_64&)> sample_place;
  std::vector<Placement> intermediates;  // given intermediate places, beside the sampled ones
  // Where hand-over poses are sampled (T_world_object positions; orientations at random).
  std::optional<Eigen::AlignedBox3d> handover_region;
  std::vector<geometry::Pose> air;  // given hand-over poses, beside the sampled ones
  Eigen::VectorXd home;             // where the robot starts and ends
};

enum class SearchMode {
  kFewestRegrasps,  // lazy Dijkstra on (re-grasps, motion time): the style is chosen by cost
  kDepthFirst,      // the paper's: the first path found going deeper first, then the merge optimiser
  kExhaustive,      // every edge planned, then the fewest re-grasps by breadth-first search (a check; slow)
};

struct ManipulationOptions {
  SearchMode mode = SearchMode::kFewestRegrasps;
  std::size_t grasps_per_place = 12;       // grasps kept per end (initial, target), spread over the reachable ones
  std::size_t target_batch = 8;            // target candidates evaluated at a time, best first
  std::size_t pairs_per_place = 12;        // both-hands holds kept per place, spread over the pairs
  std::size_t carry_pairs_per_place = 24;  // bimanual holds (grasp pairs both hands carry with) per place
  int place_samples = 240;                 // budget of intermediate places drawn
  int air_samples = 120;                   // budget of hand-over poses drawn
  double lift = 0.03;                      // m the object is lifted off (and lowered onto) a support
  double time_limit = 10.0;                // s for the whole query
  // After a first plan, how much more is tried for a better one, counted (not timed, so that a
  // seed gives the same plan on a busy machine): target batches, while the plan has re-grasps,
  // and edges planned to re-rank paths by their planned times.
  int refine_batches = 6;
  int rerank_edges = 8;
  double edge_time_limit = 0.5;     // s of sampling-based planning per edge
  double resolution = 0.01;         // rad between collision checks along a path (the motion check's own)
  bool turn_chest = true;           // let the chest turn where an arm does not reach otherwise
  std::vector<std::string> styles;  // allowed: right, left, handover, place-regrasp, bimanual; empty: all
  std::uint64_t seed = 1;           // every random choice (sampling, SBL) comes from it
};

struct ManipulationStats {
  int nodes = 0, edges = 0, edges_planned = 0, edges_failed = 0, searches = 0;
  int regrasps = 0;               // of the plan returned
  int regrasps_before_merge = 0;  // depth-first mode: before the optimiser
  int collision_checks = 0;
  int targets_evaluated = 0, targets_total = 0;
  int places_sampled = 0, places_kept = 0, air_sampled = 0, air_kept = 0;
  double seconds_nodes = 0, seconds_search = 0, seconds_edges = 0, seconds_merge = 0;
  std::vector<int> component_nodes;  // per component, in componentName order
};

struct ManipulationResult {
  bool found = false;
  std::string reason;  // why there is no plan, in words: what is missing
  Plan plan;
  std::vector<std::string> path;  // the components the plan goes through (Fig. 10 of the paper)
  ManipulationStats stats;
  std::string graphviz;  // the component graph, the solution's edges highlighted
  Placement placed;      // where the plan puts the object down
};

// Throws InputError for an unknown style.
ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options = {});
// The same with the edges' motions planned by `edges` (the default: ClosedChainEdgePlanner for the
// two-hand carries, MotionEdgePlanner for the rest).
class EdgePlanner;
ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options,
                                    EdgePlanner& edges);

}  // namespace cellplan::planning

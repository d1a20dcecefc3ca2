#pragma once
// Searches of the manipulation graph for the path from the start to the end with the fewest
// re-grasps, then the shortest motion time, and the paper's merge optimiser. Edges are planned as
// the searches follow them (by the EdgePlanner given); an edge that cannot be is never used again.

#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include "planning/edge_planner.h"
#include "planning/manipulation_graph.h"
#include "planning/manipulation_planner.h"

namespace cellplan::planning {

using Clock = std::chrono::steady_clock;

struct Deadline {
  Clock::time_point end;
  bool passed() const { return Clock::now() > end; }
  double left() const { return std::chrono::duration<double>(end - Clock::now()).count(); }
};

// What the searches rank by: re-grasps first, then motion time (estimated or planned).
struct PathCost {
  int regrasps = 0;
  double seconds = 0.0;
  bool operator<(const PathCost& o) const {
    return regrasps != o.regrasps ? regrasps < o.regrasps : seconds < o.seconds;
  }
  PathCost operator+(const PathCost& o) const { return {regrasps + o.regrasps, seconds + o.seconds}; }
};
PathCost costOf(const Edge& edge);
PathCost costOf(const ManipulationGraph& graph, const std::vector<EdgeId>& path);

enum class SearchStatus { kFound, kNoPath, kTimedOut };

struct SearchOutcome {
  SearchStatus status = SearchStatus::kNoPath;
  std::vector<EdgeId> path;
};

struct SearchContext {
  ManipulationGraph& graph;
  EdgePlanner& planner;
  std::function<bool(const Edge&)> usable;  // the edges the task's styles allow
  Deadline deadline;
  std::uint64_t seed;
  ManipulationStats& stats;

  // Plans the edge (once), counted in the stats; its seed follows from the task's and the edge.
  bool plan(EdgeId id);
};

// Lazy Dijkstra on (re-grasps, seconds): the cheapest path's unplanned edges are planned, a failed
// one dropped, and the search run again until the cheapest path is planned whole. Once one path is
// planned, the search goes on re-ranking by the planned times for up to `rerank_edges` more edges.
SearchOutcome lazyShortestPath(SearchContext& context, int rerank_edges);
// The paper's: depth first from the start, edges in the order the graph added them.
SearchOutcome depthFirst(SearchContext& context);
// Every edge planned, then a breadth-first search by re-grasps (0-1 BFS): a check of the others.
SearchOutcome exhaustive(SearchContext& context);

// The merge optimiser: any run of edges on the path that one edge of the graph replaces with fewer
// re-grasps (or as many, but fewer put-downs) is replaced, until nothing merges: a transfer after a
// transfer, a re-grasp after a re-grasp, a pick's transit with the re-grasp after it, hand-overs.
void mergePath(SearchContext& context, std::vector<EdgeId>& path);

}  // namespace cellplan::planning

#include "graph_search.h"

#include <algorithm>
#include <deque>
#include <queue>

namespace cellplan::planning {
namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Cost {
  int regrasps = 0;
  double seconds = 0.0;
  bool operator<(const Cost& o) const { return regrasps != o.regrasps ? regrasps < o.regrasps : seconds < o.seconds; }
  Cost operator+(const Cost& o) const { return {regrasps + o.regrasps, seconds + o.seconds}; }
};

Cost costOf(const Edge& e) { return {e.regrasps, e.seconds}; }

Cost costOf(const ManipulationGraph& g, const std::vector<EdgeId>& path) {
  Cost c;
  for (EdgeId e : path) c = c + costOf(g.edge(e));
  return c;
}

// The edges from the start to the end, from the edge each hold was reached by.
std::vector<EdgeId> pathTo(const ManipulationGraph& g, const std::vector<std::optional<EdgeId>>& via) {
  std::vector<EdgeId> path;
  for (HoldId h = ManipulationGraph::kEnd; h != ManipulationGraph::kStart; h = g.edge(*via[h.index()]).from)
    path.push_back(*via[h.index()]);
  std::reverse(path.begin(), path.end());
  return path;
}

std::optional<std::vector<EdgeId>> dijkstra(SearchContext& c) {
  const ManipulationGraph& g = c.graph;
  const auto t = Clock::now();
  ++c.stats.searches;
  std::vector<Cost> best(g.holdCount(), {1 << 30, 0.0});
  std::vector<std::optional<EdgeId>> via(g.holdCount());
  using Item = std::pair<Cost, std::uint32_t>;
  // Ties broken by the hold's index: the order the graph was built in, never an address.
  auto worse = [](const Item& x, const Item& y) { return y.first < x.first || (!(x.first < y.first) && y.second < x.second); };
  std::priority_queue<Item, std::vector<Item>, decltype(worse)> open(worse);
  best[0] = {0, 0.0};
  open.push({best[0], 0});
  while (!open.empty()) {
    const auto [cost, s] = open.top();
    open.pop();
    if (best[s] < cost || HoldId(s) == ManipulationGraph::kEnd) continue;
    for (EdgeId ei : g.out(HoldId(s))) {
      const Edge& e = g.edge(ei);
      if (e.status == EdgeStatus::kInvalid || !c.usable(e)) continue;
      const Cost next = cost + costOf(e);
      if (next < best[e.to.index()]) {
        best[e.to.index()] = next;
        via[e.to.index()] = ei;
        open.push({next, e.to.value()});
      }
    }
  }
  c.stats.seconds_search += since(t);
  if (!via[ManipulationGraph::kEnd.index()]) return std::nullopt;
  return pathTo(g, via);
}

}  // namespace

bool SearchContext::plan(EdgeId id) {
  Edge& e = graph.edge(id);
  if (e.status != EdgeStatus::kUnknown) return e.status == EdgeStatus::kValid;
  const auto t = Clock::now();
  ++stats.edges_planned;
  const bool ok = planner.plan(graph, e, seed * 1000003ULL + id.value(), std::max(0.05, deadline.left()));
  if (!ok) ++stats.edges_failed;
  stats.seconds_edges += since(t);
  return ok;
}

int regraspsOf(const ManipulationGraph& g, const std::vector<EdgeId>& path) { return costOf(g, path).regrasps; }

SearchOutcome lazyShortestPath(SearchContext& c, int rerank_edges) {
  std::optional<std::vector<EdgeId>> planned;  // the cheapest path planned whole so far
  int planned_at = 0;                          // edges planned when it was found
  while (!c.deadline.passed()) {
    const auto path = dijkstra(c);
    if (!path) break;
    if (std::all_of(path->begin(), path->end(), [&](EdgeId e) { return c.graph.edge(e).status == EdgeStatus::kValid; }))
      return {SearchStatus::kFound, *path};  // the cheapest under planned times where known
    if (planned && c.stats.edges_planned - planned_at >= rerank_edges) break;
    bool whole = true;
    for (EdgeId e : *path) {
      if (!c.plan(e)) {
        whole = false;
        break;
      }
    }
    if (whole && (!planned || costOf(c.graph, *path) < costOf(c.graph, *planned))) {
      if (!planned) planned_at = c.stats.edges_planned;
      planned = *path;
    }
  }
  if (planned) return {SearchStatus::kFound, *planned};
  return {c.deadline.passed() ? SearchStatus::kTimedOut : SearchStatus::kNoPath, {}};
}

SearchOutcome depthFirst(SearchContext& c) {
  const auto t = Clock::now();
  ++c.stats.searches;
  std::vector<char> visited(c.graph.holdCount(), 0);
  std::vector<EdgeId> path;
  const std::function<bool(HoldId)> visit = [&](HoldId s) {
    if (s == ManipulationGraph::kEnd) return true;
    if (c.deadline.passed()) return false;
    visited[s.index()] = 1;
    for (EdgeId ei : c.graph.out(s)) {
      const Edge& e = c.graph.edge(ei);
      if (visited[e.to.index()] || !c.usable(e) || !c.plan(ei)) continue;
      path.push_back(ei);
      if (visit(e.to)) return true;
      path.pop_back();
    }
    return false;
  };
  const bool found = visit(ManipulationGraph::kStart);
  c.stats.seconds_search += since(t);
  if (found) return {SearchStatus::kFound, path};
  return {c.deadline.passed() ? SearchStatus::kTimedOut : SearchStatus::kNoPath, {}};
}

SearchOutcome exhaustive(SearchContext& c) {
  for (std::size_t i = 0; i < c.graph.edgeCount() && !c.deadline.passed(); ++i)
    if (c.usable(c.graph.edge(EdgeId(static_cast<std::uint32_t>(i))))) c.plan(EdgeId(static_cast<std::uint32_t>(i)));
  if (c.deadline.passed()) return {SearchStatus::kTimedOut, {}};
  const auto t = Clock::now();
  ++c.stats.searches;
  const ManipulationGraph& g = c.graph;
  std::vector<int> best(g.holdCount(), 1 << 30);
  std::vector<std::optional<EdgeId>> via(g.holdCount());
  std::deque<HoldId> open{ManipulationGraph::kStart};
  best[0] = 0;
  while (!open.empty()) {
    const HoldId s = open.front();
    open.pop_front();
    for (EdgeId ei : g.out(s)) {
      const Edge& e = g.edge(ei);
      if (e.status != EdgeStatus::kValid) continue;
      const int next = best[s.index()] + e.regrasps;
      if (next >= best[e.to.index()]) continue;
      best[e.to.index()] = next;
      via[e.to.index()] = ei;
      if (e.regrasps == 0) open.push_front(e.to);
      else open.push_back(e.to);
    }
  }
  c.stats.seconds_search += since(t);
  if (!via[ManipulationGraph::kEnd.index()]) return {SearchStatus::kNoPath, {}};
  return {SearchStatus::kFound, pathTo(g, via)};
}

void mergePath(SearchContext& c, std::vector<EdgeId>& path) {
  for (bool merged = true; merged && !c.deadline.passed();) {
    merged = false;
    // The longest run first: it saves the most.
    for (std::size_t span = path.size(); span >= 2 && !merged; --span) {
      for (std::size_t i = 0; i + span <= path.size() && !merged; ++i) {
        const std::vector<EdgeId> run(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(i + span));
        const HoldId from = c.graph.edge(run.front()).from, to = c.graph.edge(run.back()).to;
        if (from == to) {  // the run comes back where it began: drop it
          path.erase(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(i + span));
          merged = true;
          break;
        }
        const int run_regrasps = regraspsOf(c.graph, run);
        for (EdgeId ei : c.graph.out(from)) {
          const Edge& direct = c.graph.edge(ei);
          if (direct.to != to || direct.regrasps > run_regrasps || !c.usable(direct) || !c.plan(ei)) continue;
          path.erase(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(i + span));
          path.insert(path.begin() + static_cast<long>(i), ei);
          merged = true;
          break;
        }
      }
    }
  }
}

}  // namespace cellplan::planning

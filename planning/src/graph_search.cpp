#include "graph_search.h"

#include <algorithm>
#include <deque>
#include <queue>

namespace cellplan::planning {
namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

using Cost = PathCost;

// A carry that sets the object down at a placement, with the grasp it came with, may not be
// followed by one that lifts it again with that grasp: it would be put down and taken up for
// nothing, resting where no hand lets go of it. The searches run over (hold, set down) states.
bool setsDown(const Edge& e) {
  return e.kind == EdgeKind::kTransfer || e.kind == EdgeKind::kHandoverOut || e.kind == EdgeKind::kBimanualCarry;
}
bool liftsAgain(const Edge& e) {
  return e.kind == EdgeKind::kTransfer || e.kind == EdgeKind::kHandoverIn || e.kind == EdgeKind::kBimanualCarry;
}
std::size_t stateAfter(const Edge& e) { return 2 * e.to.index() + (setsDown(e) ? 1 : 0); }
bool mayFollow(const Edge& before, const Edge& after) { return !(setsDown(before) && liftsAgain(after)); }

struct Reached {
  std::vector<std::optional<EdgeId>> via;  // per state: the edge it was reached by
  std::vector<std::size_t> from;           // per state: the state that edge left
};

// The edges from the start to the end state `end`.
std::vector<EdgeId> pathTo(const Reached& r, std::size_t end) {
  std::vector<EdgeId> path;
  for (std::size_t s = end; s != 2 * ManipulationGraph::kStart.index(); s = r.from[s]) path.push_back(*r.via[s]);
  std::reverse(path.begin(), path.end());
  return path;
}

// The end state reached, if any (a place edge sets nothing down: the object is let go).
std::optional<std::size_t> endOf(const Reached& r) {
  for (std::size_t s : {2 * ManipulationGraph::kEnd.index(), 2 * ManipulationGraph::kEnd.index() + 1})
    if (r.via[s]) return s;
  return std::nullopt;
}

std::optional<std::vector<EdgeId>> dijkstra(SearchContext& c) {
  const ManipulationGraph& g = c.graph;
  const auto t = Clock::now();
  ++c.stats.searches;
  const std::size_t states = 2 * g.holdCount();
  std::vector<Cost> best(states, {1 << 30, 0.0});
  Reached r{std::vector<std::optional<EdgeId>>(states), std::vector<std::size_t>(states, 0)};
  using Item = std::pair<Cost, std::size_t>;
  // Ties broken by the state's index: the order the graph was built in, never an address.
  auto worse = [](const Item& x, const Item& y) {
    return y.first < x.first || (!(x.first < y.first) && y.second < x.second);
  };
  std::priority_queue<Item, std::vector<Item>, decltype(worse)> open(worse);
  best[0] = {0, 0.0};
  open.push({best[0], 0});
  while (!open.empty()) {
    const auto [cost, s] = open.top();
    open.pop();
    if (best[s] < cost || HoldId(static_cast<std::uint32_t>(s / 2)) == ManipulationGraph::kEnd) continue;
    for (EdgeId ei : g.out(HoldId(static_cast<std::uint32_t>(s / 2)))) {
      const Edge& e = g.edge(ei);
      if (e.status == EdgeStatus::kInvalid || !c.usable(e)) continue;
      if (s % 2 == 1 && liftsAgain(e)) continue;
      const Cost next = cost + costOf(e);
      const std::size_t to = stateAfter(e);
      if (next < best[to]) {
        best[to] = next;
        r.via[to] = ei;
        r.from[to] = s;
        open.push({next, to});
      }
    }
  }
  c.stats.seconds_search += since(t);
  const auto end = endOf(r);
  if (!end) return std::nullopt;
  return pathTo(r, *end);
}

}  // namespace

PathCost costOf(const Edge& e) { return {e.regrasps, e.seconds}; }

PathCost costOf(const ManipulationGraph& g, const std::vector<EdgeId>& path) {
  PathCost c;
  for (EdgeId e : path) c = c + costOf(g.edge(e));
  return c;
}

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
      if (visited[e.to.index()] || !c.usable(e)) continue;
      if (!path.empty() && !mayFollow(c.graph.edge(path.back()), e)) continue;
      if (!c.plan(ei)) continue;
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
  const std::size_t states = 2 * g.holdCount();
  std::vector<int> best(states, 1 << 30);
  Reached r{std::vector<std::optional<EdgeId>>(states), std::vector<std::size_t>(states, 0)};
  std::deque<std::size_t> open{0};
  best[0] = 0;
  while (!open.empty()) {
    const std::size_t s = open.front();
    open.pop_front();
    for (EdgeId ei : g.out(HoldId(static_cast<std::uint32_t>(s / 2)))) {
      const Edge& e = g.edge(ei);
      if (e.status != EdgeStatus::kValid || (s % 2 == 1 && liftsAgain(e))) continue;
      const int next = best[s] + e.regrasps;
      const std::size_t to = stateAfter(e);
      if (next >= best[to]) continue;
      best[to] = next;
      r.via[to] = ei;
      r.from[to] = s;
      if (e.regrasps == 0)
        open.push_front(to);
      else
        open.push_back(to);
    }
  }
  c.stats.seconds_search += since(t);
  const auto end = endOf(r);
  if (!end) return {SearchStatus::kNoPath, {}};
  return {SearchStatus::kFound, pathTo(r, *end)};
}

void mergePath(SearchContext& c, std::vector<EdgeId>& path) {
  for (bool merged = true; merged && !c.deadline.passed();) {
    merged = false;
    // The longest run first: it saves the most.
    for (std::size_t span = path.size(); span >= 2 && !merged; --span) {
      for (std::size_t i = 0; i + span <= path.size() && !merged; ++i) {
        const std::vector<EdgeId> run(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(i + span));
        const HoldId from = c.graph.edge(run.front()).from, to = c.graph.edge(run.back()).to;
        if (from == to &&
            (i == 0 || i + span >= path.size() || mayFollow(c.graph.edge(path[i - 1]), c.graph.edge(path[i + span])))) {
          // The run comes back where it began: drop it.
          path.erase(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(i + span));
          merged = true;
          break;
        }
        if (from == to) continue;
        const int run_regrasps = costOf(c.graph, run).regrasps;
        for (EdgeId ei : c.graph.out(from)) {
          const Edge& direct = c.graph.edge(ei);
          if (direct.to != to || direct.regrasps > run_regrasps || !c.usable(direct)) continue;
          if (i > 0 && !mayFollow(c.graph.edge(path[i - 1]), direct)) continue;
          if (i + span < path.size() && !mayFollow(direct, c.graph.edge(path[i + span]))) continue;
          if (!c.plan(ei)) continue;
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

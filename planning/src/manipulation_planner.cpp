#include "planning/manipulation_planner.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "geometry/errors.h"
#include "graph_builder.h"
#include "graph_search.h"
#include "plan_assembly.h"
#include "planning/closed_chain_edge_planner.h"

namespace cellplan::planning {
namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The edges the object's hands rule and a task's styles allow. Both hands: no edge that holds it
// up with one; one hand: no two-hand carry. A style that changes hands (handover, place-regrasp)
// allows every arm; without one, only the named arms hold the object; bimanual allows the
// two-hand carries.
std::function<bool(const Edge&)> allowedBy(const std::vector<std::string>& styles, Hands hands,
                                           const ManipulationGraph& graph) {
  const auto handsAllow = [hands](const Edge& e) {
    if (hands == Hands::kBoth) return !carriesWithOneHand(e.kind);
    if (hands == Hands::kOne) return !isBimanual(e.kind);
    return true;
  };
  if (styles.empty()) return handsAllow;
  std::set<std::string> allowed(styles.begin(), styles.end());
  for (const std::string& s : styles) {
    const auto& arms = graph.armNames();
    if (s != "handover" && s != "place-regrasp" && s != "bimanual" &&
        std::find(arms.begin(), arms.end(), s) == arms.end())
      throw geometry::InputError("unknown style '" + s + "' (an arm's name, handover, place-regrasp or bimanual)");
  }
  const bool handover = allowed.count("handover") > 0, regrasp = allowed.count("place-regrasp") > 0;
  const bool bimanual = allowed.count("bimanual") > 0;
  return [=, &graph](const Edge& e) {
    if (!handsAllow(e)) return false;
    if (isBimanual(e.kind)) return bimanual;
    if (e.kind == EdgeKind::kHandoverIn) return handover;
    if (e.kind == EdgeKind::kRegrasp || e.kind == EdgeKind::kJoin) return regrasp;
    if (e.kind == EdgeKind::kPick && !handover && !regrasp) {
      const Hold& h = graph.hold(e.to);
      return allowed.count(graph.armNames()[static_cast<std::size_t>(h.hands.front().arm)]) > 0;
    }
    return true;
  };
}

std::string armList(const std::set<int>& arms, const ManipulationGraph& graph) {
  std::string s;
  for (int a : arms) {
    if (!s.empty()) s += " and ";
    s += graph.armNames()[static_cast<std::size_t>(a)];
  }
  return s.empty() ? "no arm" : s;
}

// Why there is no plan, naming what is missing.
std::string whyNoPlan(const ManipulationGraph& graph, const GraphBuilder& builder, const ManipulationStats& st,
                      const ManipulationProblem& problem, bool timed_out, double time_limit) {
  std::ostringstream why;
  if (timed_out) why << "no plan within the time limit of " << time_limit << " s; ";
  if (problem.hands.hands == Hands::kBoth) {
    why << "it needs both hands (" << problem.hands.reason << ") but ";
    const std::set<int> start_arms = builder.armsAt(PlaceKind::kInitial),
                        target_arms = builder.armsAt(PlaceKind::kTarget);
    if (problem.grasp_pairs.empty())
      why << "it has no pair of grasps on opposite sides that the hands can share";
    else if (!builder.bimanualAt(PlaceKind::kInitial))
      why << "no pair of grasps is taken by both arms at once where it is (" << armList(start_arms, graph) << " reach"
          << (start_arms.size() == 1 ? "es" : "") << " a grasp there)";
    else if (!builder.bimanualAt(PlaceKind::kTarget))
      why << "no pair of grasps is taken by both arms at once at the " << st.targets_evaluated
          << " target placements tried (" << armList(target_arms, graph) << " reach"
          << (target_arms.size() == 1 ? "es" : "") << " a grasp there)";
    else
      why << "the two-hand motions of every path could not be planned: " << st.edges_planned << " edges tried, "
          << st.edges_failed << " without a collision-free motion";
    return why.str();
  }
  const int need = builder.neededRegrasps();
  const std::set<int> start_arms = builder.armsAt(PlaceKind::kInitial),
                      target_arms = builder.armsAt(PlaceKind::kTarget);
  if (need >= GraphBuilder::kUnreachable) {
    why << "the object must change grasp (" << armList(start_arms, graph) << " where it is, "
        << armList(target_arms, graph) << " at the " << st.targets_evaluated << " target placements tried) but ";
    if (st.places_kept == 0)
      why << "no intermediate place was found that the arm letting go and another grasp both reach";
    else
      why << "the " << st.places_kept << " intermediate places kept do not connect the grasps";
    why << " (" << st.places_sampled << " drawn";
    if (!problem.sample_place && problem.intermediates.empty()) why << ": the cell has none to offer";
    why << "), and ";
    if (st.air_kept == 0)
      why << "no collision-free hand-over pose was found";
    else
      why << "the " << st.air_kept << " hand-over poses kept do not connect them";
    why << " (" << st.air_sampled << " drawn)";
  } else {
    why << "the graph joins the object's place to a target with " << need << " re-grasp" << (need == 1 ? "" : "s")
        << ", but the motions of every such path could not be planned: " << st.edges_planned << " edges tried, "
        << st.edges_failed << " without a collision-free motion";
  }
  const std::vector<int> sizes = graph.componentSizes();
  why << "; holds: ";
  bool first = true;
  for (int c = 0; c < kComponents; ++c) {
    if (sizes[static_cast<std::size_t>(c)] == 0) continue;
    why << (first ? "" : ", ") << componentName(c) << " " << sizes[static_cast<std::size_t>(c)];
    first = false;
  }
  if (first) why << "none";
  return why.str();
}

// A sanitizer build (scripts/sanitize.sh) runs the planner several times slower: its wall-clock
// caps are scaled by as much, so that it makes the plans the release build makes (iteration
// counts decide those; the caps only bound them) and its tests check the same plans.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr double kWallClockScale = 10.0;
#else
constexpr double kWallClockScale = 1.0;
#endif

}  // namespace

ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options) {
  const double edge_time_limit = options.edge_time_limit * kWallClockScale;
  MotionEdgePlanner motions(*problem.world, *problem.object, options.resolution, edge_time_limit);
  ClosedChainEdgePlanner edges(*problem.world, *problem.object, options.resolution, edge_time_limit, motions);
  return planManipulation(problem, options, edges);
}

ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options,
                                    EdgePlanner& edge_planner) {
  const auto start = Clock::now();
  ManipulationResult result;
  ManipulationStats& st = result.stats;
  std::vector<std::string> arms;
  for (const auto& a : problem.world->robot().arms()) arms.push_back(a.name);
  ManipulationGraph graph(arms);
  const auto usable = allowedBy(options.styles, problem.hands.hands, graph);
  GraphBuilder builder(problem, options, graph, st);
  const Deadline deadline{start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(options.time_limit * kWallClockScale))};
  SearchContext context{graph, edge_planner, usable, deadline, options.seed, st};
  st.targets_total = static_cast<int>(problem.targets.size());

  const auto finish = [&](const std::vector<EdgeId>& solution) -> ManipulationResult& {
    st.nodes = static_cast<int>(graph.holdCount());
    st.edges = static_cast<int>(graph.edgeCount());
    st.component_nodes = graph.componentSizes();
    st.collision_checks += edge_planner.collisionChecks();
    st.seconds_nodes = std::max(0.0, since(start) - st.seconds_search - st.seconds_edges - st.seconds_merge);
    result.graphviz = graphviz(graph, solution);
    return result;
  };

  if (problem.hands.too_heavy) {
    result.reason = problem.hands.reason;
    return finish({});
  }
  builder.begin();
  if (!builder.holdsAt(PlaceKind::kInitial)) {
    result.reason = "no hand reaches the object where it is (no collision-free grasp at the initial pose)";
    return finish({});
  }
  std::optional<std::vector<EdgeId>> best;
  int refine_batches = -1;  // target batches left to look for a better plan; -1 until there is one
  bool timed_out = false;
  while (!(timed_out = deadline.passed())) {
    const bool more_targets = builder.addTargetBatch();
    if (!builder.holdsAt(PlaceKind::kTarget)) {
      if (more_targets) continue;
      result.reason = problem.targets.empty() ? "no target placement"
                                              : "no hand reaches the object at any of the " +
                                                    std::to_string(problem.targets.size()) + " target placements";
      return finish({});
    }
    builder.sample(deadline, 24);
    const std::size_t edges_before = graph.edgeCount();
    const SearchOutcome found = options.mode == SearchMode::kFewestRegrasps
                                    ? lazyShortestPath(context, options.rerank_edges)
                                : options.mode == SearchMode::kDepthFirst ? depthFirst(context)
                                                                          : exhaustive(context);
    if (found.status == SearchStatus::kFound) {
      if (!best || costOf(graph, found.path) < costOf(graph, *best)) best = found.path;
      refine_batches = refine_batches < 0 ? options.refine_batches : refine_batches - 1;
      // A plan with no re-grasp, or every candidate seen, or the batches to improve spent: done.
      if (costOf(graph, *best).regrasps == 0 || !builder.targetsLeft() || refine_batches <= 0) break;
      continue;
    }
    if (best) {
      if (!builder.targetsLeft() || --refine_batches <= 0) break;
      continue;
    }
    if (builder.targetsLeft()) continue;
    // Every path's motions failed: offer the start's grasps other ways, while samples are left.
    if (!builder.samplesLeft()) break;
    builder.sampleAlternatives(deadline, 4);
    if (graph.edgeCount() == edges_before && !builder.samplesLeft()) break;
  }
  if (!best) {
    result.reason = whyNoPlan(graph, builder, st, problem, timed_out, options.time_limit);
    return finish({});
  }
  std::vector<EdgeId> path = *best;
  st.regrasps_before_merge = costOf(graph, path).regrasps;
  if (options.mode == SearchMode::kDepthFirst) {
    const auto t = Clock::now();
    mergePath(context, path);
    st.seconds_merge = since(t);
  }
  result.found = true;
  st.regrasps = costOf(graph, path).regrasps;
  assemblePlan(graph, builder.grasps(), path, result);
  finish(path);
  result.plan.stats = {{"regrasps", st.regrasps},
                       {"regrasps_before_merge", st.regrasps_before_merge},
                       {"graph_holds", st.nodes},
                       {"graph_edges", st.edges},
                       {"edges_planned", st.edges_planned},
                       {"edges_failed", st.edges_failed},
                       {"searches", st.searches},
                       {"targets_evaluated", st.targets_evaluated},
                       {"targets_total", st.targets_total},
                       {"places_sampled", st.places_sampled},
                       {"places_kept", st.places_kept},
                       {"air_sampled", st.air_sampled},
                       {"air_kept", st.air_kept},
                       {"seconds_nodes", st.seconds_nodes},
                       {"seconds_search", st.seconds_search},
                       {"seconds_edges", st.seconds_edges},
                       {"seconds_merge", st.seconds_merge},
                       {"collision_checks", st.collision_checks}};
  return result;
}

}  // namespace cellplan::planning

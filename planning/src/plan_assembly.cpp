#include "plan_assembly.h"

#include <map>
#include <set>
#include <sstream>

namespace cellplan::planning {

std::string styleOf(const ManipulationGraph& g, const std::vector<EdgeId>& path) {
  std::set<int> arms;
  bool handover = false, place_regrasp = false, bimanual = false;
  for (EdgeId ei : path) {
    const Edge& e = g.edge(ei);
    bimanual = bimanual || e.kind == EdgeKind::kBimanualCarry;
    handover = handover || e.kind == EdgeKind::kHandoverIn;
    place_regrasp = place_regrasp || e.kind == EdgeKind::kRegrasp || e.kind == EdgeKind::kJoin;
    for (const Leg& l : e.legs)
      if (l.arm >= 0 && l.kind != StepKind::kTransit) arms.insert(l.arm);
  }
  if (bimanual)
    return handover || place_regrasp ? "bimanual+" + std::string(handover ? "handover" : "place-regrasp") : "bimanual";
  if (handover && place_regrasp) return "handover+place-regrasp";
  if (handover) return "handover";
  if (place_regrasp) return "place-regrasp";
  return arms.size() == 1 ? g.armNames()[static_cast<std::size_t>(*arms.begin())] : "bimanual";
}

void assemblePlan(const ManipulationGraph& g, const std::vector<Grasp>& grasps, const std::vector<EdgeId>& path,
                  ManipulationResult& result) {
  const auto graspId = [&](const std::optional<int>& index) -> std::optional<int> {
    if (!index) return std::nullopt;
    return grasps[static_cast<std::size_t>(*index)].id;
  };
  for (EdgeId ei : path) {
    const Edge& e = g.edge(ei);
    for (std::size_t k = 0; k < e.legs.size(); ++k) {
      const Leg& l = e.legs[k];
      PlanStep step;
      step.kind = l.kind;
      step.arm = l.arm < 0 ? "both" : g.armNames()[static_cast<std::size_t>(l.arm)];
      step.grasp = graspId(l.grasp);
      step.other_grasp = graspId(l.other_grasp);
      const Place& place = g.place(l.place);
      if (place.kind != PlaceKind::kAir) step.placement = place.placement.id;
      step.path = e.paths[k];
      result.plan.steps.push_back(std::move(step));
    }
    // Both a one-hand and a two-hand place put the object down where its hold was.
    if (e.kind == EdgeKind::kPlace || e.kind == EdgeKind::kBimanualPlace)
      result.placed = g.place(g.hold(e.from).place).placement;
    const int c = g.component(e.to);
    if (c >= 0) {
      const std::string name = componentName(c);
      if (result.path.empty() || result.path.back() != name) result.path.push_back(name);
    }
  }
  result.plan.style = styleOf(g, path);
}

std::string graphviz(const ManipulationGraph& g, const std::vector<EdgeId>& solution) {
  std::map<std::pair<int, int>, int> links;
  std::set<std::pair<int, int>> used;
  const auto component = [&](HoldId h) {
    return h == ManipulationGraph::kStart ? -1 : h == ManipulationGraph::kEnd ? -2 : g.component(h);
  };
  for (std::size_t i = 0; i < g.edgeCount(); ++i) {
    const Edge& e = g.edge(EdgeId(static_cast<std::uint32_t>(i)));
    if (e.status != EdgeStatus::kInvalid) ++links[{component(e.from), component(e.to)}];
  }
  for (EdgeId ei : solution) used.insert({component(g.edge(ei).from), component(g.edge(ei).to)});
  const std::vector<int> sizes = g.componentSizes();
  std::ostringstream s;
  s << "digraph manipulation_graph {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  s << "  start [label=\"start\", shape=ellipse];\n  done [label=\"done\", shape=ellipse];\n";
  for (int c = 0; c < kComponents; ++c) {
    const int n = sizes[static_cast<std::size_t>(c)];
    s << "  c" << c << " [label=\"" << componentName(c) << "\\n"
      << n << " holds\"" << (n ? "" : ", color=gray") << "];\n";
  }
  // Appended rather than `"c" + std::to_string(c)`, which GCC 12 misreads as an overlapping copy (-Wrestrict).
  const auto name = [](int c) -> std::string {
    if (c == -1) return "start";
    if (c == -2) return "done";
    std::string n = "c";
    n += std::to_string(c);
    return n;
  };
  for (const auto& [key, count] : links) {
    if (key.first == key.second && !used.count(key)) continue;
    const bool on_path = used.count(key) > 0;
    s << "  " << name(key.first) << " -> " << name(key.second) << " [label=\"" << count << "\""
      << (on_path ? ", color=red, penwidth=3" : ", color=gray60") << "];\n";
  }
  s << "}\n";
  return s.str();
}

}  // namespace cellplan::planning

#include "planning/manipulation_graph.h"

namespace cellplan::planning {

std::string_view toString(PlaceKind kind) {
  switch (kind) {
    case PlaceKind::kInitial:
      return "initial";
    case PlaceKind::kIntermediate:
      return "intermediate";
    case PlaceKind::kTarget:
      return "target";
    case PlaceKind::kAir:
      return "air";
  }
  return "?";
}

std::string_view toString(EdgeKind kind) {
  switch (kind) {
    case EdgeKind::kPick:
      return "pick";
    case EdgeKind::kPlace:
      return "place";
    case EdgeKind::kTransfer:
      return "transfer";
    case EdgeKind::kRegrasp:
      return "re-grasp";
    case EdgeKind::kJoin:
      return "second hand";
    case EdgeKind::kLeave:
      return "let go";
    case EdgeKind::kHandoverIn:
      return "hand-over";
    case EdgeKind::kHandoverOut:
      return "hand-over out";
    case EdgeKind::kBimanualPick:
      return "two-hand pick";
    case EdgeKind::kBimanualCarry:
      return "two-hand carry";
    case EdgeKind::kBimanualPlace:
      return "two-hand place";
  }
  return "?";
}

bool carriesWithOneHand(EdgeKind kind) {
  return kind == EdgeKind::kTransfer || kind == EdgeKind::kHandoverIn || kind == EdgeKind::kHandoverOut;
}

bool isBimanual(EdgeKind kind) {
  return kind == EdgeKind::kBimanualPick || kind == EdgeKind::kBimanualCarry || kind == EdgeKind::kBimanualPlace;
}

std::string componentName(int c) {
  if (c == 9) return "both hands, in the air";
  static const char* places[] = {"initial", "intermediate", "target"};
  static const char* hands[] = {"right", "left", "both"};
  return std::string(places[c / 3]) + " placement, " + hands[c % 3] + " hand" + (c % 3 == 2 ? "s" : "");
}

ManipulationGraph::ManipulationGraph(std::vector<std::string> arm_names) : arm_names_(std::move(arm_names)) {}

PlaceId ManipulationGraph::addPlace(Place place) {
  places_.push_back(std::move(place));
  return PlaceId(static_cast<std::uint32_t>(places_.size() - 1));
}

HoldId ManipulationGraph::addHold(Hold hold) {
  holds_.push_back(std::move(hold));
  out_.emplace_back();
  return HoldId(static_cast<std::uint32_t>(holds_.size() - 1));
}

EdgeId ManipulationGraph::addEdge(Edge edge) {
  const EdgeId id(static_cast<std::uint32_t>(edges_.size()));
  out_[edge.from.index()].push_back(id);
  edges_.push_back(std::move(edge));
  return id;
}

int ManipulationGraph::component(HoldId id) const {
  const Hold& h = hold(id);
  if (h.hands.empty()) return -1;
  const PlaceKind k = place(h.place).kind;
  if (k == PlaceKind::kAir) return 9;
  const int hand = h.hands.size() > 1                                                     ? 2
                   : arm_names_[static_cast<std::size_t>(h.hands.front().arm)] == "right" ? 0
                                                                                          : 1;
  return static_cast<int>(k) * 3 + hand;
}

std::vector<int> ManipulationGraph::componentSizes() const {
  std::vector<int> sizes(kComponents, 0);
  for (std::size_t i = 0; i < holds_.size(); ++i) {
    const int c = component(HoldId(static_cast<std::uint32_t>(i)));
    if (c >= 0) ++sizes[static_cast<std::size_t>(c)];
  }
  return sizes;
}

}  // namespace cellplan::planning

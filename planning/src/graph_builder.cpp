#include "graph_builder.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "geometry/arm_ik.h"

namespace cellplan::planning {
namespace {

using Config = Eigen::VectorXd;
using geometry::Pose;

// Up to n of the sorted, distinct values, spread over them.
std::vector<int> spread(std::vector<int> ids, std::size_t n) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<int> out;
  const double step = std::max(1.0, static_cast<double>(ids.size()) / static_cast<double>(std::max<std::size_t>(n, 1)));
  for (double k = 0; k < static_cast<double>(ids.size()); k += step) out.push_back(ids[static_cast<std::size_t>(k)]);
  return out;
}

// A rotation drawn uniformly (Shoemake's method).
Eigen::Quaterniond randomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double a = u(rng), b = 2 * M_PI * u(rng), c = 2 * M_PI * u(rng);
  return Eigen::Quaterniond(std::sqrt(a) * std::cos(c), std::sqrt(1 - a) * std::sin(b), std::sqrt(1 - a) * std::cos(b),
                            std::sqrt(a) * std::sin(c));
}

// The (arm, grasp)s reaching in a list.
std::set<std::pair<std::string, int>> armGrasps(const std::vector<ReachableGrasp>& reach) {
  std::set<std::pair<std::string, int>> out;
  for (const ReachableGrasp& r : reach) out.insert({r.arm, r.grasp});
  return out;
}

}  // namespace

// The grasps of the best pairs (up to carry_pairs_per_place) that two different arms take in every
// one of `reaches`: a two-hand carry needs both grasps of one pair in the graph.
std::set<int> GraphBuilder::pairGrasps(const std::vector<const std::vector<ReachableGrasp>*>& reaches) const {
  std::vector<std::set<std::pair<std::string, int>>> sets;
  for (const auto* r : reaches) sets.push_back(armGrasps(*r));
  const auto taken = [&](int g0, int g1) {
    const std::string& arm0 = robot_.arms().front().name;
    const std::string& arm1 = robot_.arms().back().name;
    return std::all_of(sets.begin(), sets.end(), [&](const auto& set) {
      return set.count({arm0, g0}) && set.count({arm1, g1});
    });
  };
  std::set<int> out;
  std::size_t n = 0;
  for (const GraspPair& p : problem_.grasp_pairs) {
    if (n >= options_.carry_pairs_per_place || robot_.arms().size() < 2) break;
    if (!taken(p.first, p.second) && !taken(p.second, p.first)) continue;
    out.insert(p.first), out.insert(p.second), ++n;
  }
  return out;
}

GraphBuilder::GraphBuilder(const ManipulationProblem& p, const ManipulationOptions& o, ManipulationGraph& g,
                           ManipulationStats& stats)
    : problem_(p),
      options_(o),
      graph_(g),
      stats_(stats),
      robot_(p.world->robot()),
      geometry_(collisionGeometry(*p.object)),
      hull_(hullGeometry(*p.object)),
      data_(*p.world),
      rng_(o.seed) {
  for (const auto& arm : robot_.arms()) {
    hands_.push_back(handModel(robot_, arm));
    arm_variables_.push_back(robot_.groups()[arm.group].variables);
  }
  grasps_ = p.grasps;
  for (std::size_t i = 0; i < grasps_.size(); ++i) grasps_[i].id = static_cast<int>(i);
  for (std::size_t i = 0; i < p.grasp_pairs.size(); ++i) {
    const GraspPair& pair = p.grasp_pairs[i];
    pair_index_[{std::min(pair.first, pair.second), std::max(pair.first, pair.second)}] = static_cast<int>(i);
  }
}

int GraphBuilder::key(const HandHold& h) const {
  return (h.grasp * static_cast<int>(hands_.size()) + h.arm) * 2 + (h.flipped ? 1 : 0);
}

// reachableGrasps over the places split between the machine's cores (each thread with its own
// collision workspace, the world shared read-only); the result in place order whatever the timing.
std::vector<ReachableGrasp> GraphBuilder::reach(const std::vector<int>& ids,
                                                const std::vector<Placement>& places) const {
  std::vector<Grasp> grasps;
  for (int g : ids) grasps.push_back(grasps_[static_cast<std::size_t>(g)]);
  GraspReachRequest request;
  request.seed = problem_.home;
  request.turn_chest = options_.turn_chest;
  const std::size_t threads = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), places.size());
  if (threads <= 1) return reachableGrasps(*problem_.world, *problem_.object, grasps, places, request);
  std::vector<std::vector<ReachableGrasp>> parts(threads);
  std::vector<std::thread> workers;
  for (std::size_t t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      std::vector<Placement> mine;
      for (std::size_t i = t; i < places.size(); i += threads) mine.push_back(places[i]);
      parts[t] = reachableGrasps(*problem_.world, *problem_.object, grasps, mine, request);
    });
  }
  for (auto& w : workers) w.join();
  std::vector<ReachableGrasp> all;
  for (const Placement& pl : places)
    for (const auto& part : parts)
      for (const ReachableGrasp& r : part)
        if (r.placement == pl.id) all.push_back(r);
  return all;
}

// The configuration with `arm`'s joints, its hand and the chest from `source`, the rest from `base`.
Config GraphBuilder::withArm(const Config& base, const Config& source, int arm) const {
  Config q = base;
  const geometry::Arm& a = robot_.arms()[static_cast<std::size_t>(arm)];
  for (int v : arm_variables_[static_cast<std::size_t>(arm)]) q[v] = source[v];
  for (int v : robot_.groups()[*a.hand].variables) q[v] = source[v];
  for (int v : a.base_variables) q[v] = source[v];
  return q;
}

bool GraphBuilder::lifted(const Place& place, HandHold& h) {
  const geometry::ArmIkSolver solver(robot_, robot_.arms()[static_cast<std::size_t>(h.arm)].name);
  Pose T = place.placement.T_world_object * h.T_object_tcp;
  T.translation().z() += options_.lift;
  const auto solutions = solver.solve(T, {h.q_grasp}).solutions;
  const auto nearest = std::min_element(solutions.begin(), solutions.end(), [&](const Config& a, const Config& b) {
    return (a - h.q_grasp).squaredNorm() < (b - h.q_grasp).squaredNorm();
  });
  if (nearest == solutions.end()) return false;
  const Config& q = *nearest;  // the seed (q_grasp, hand closed) with the arm set
  geometry::MovableObject m =
      heldObject(*problem_.object, geometry_, hands_[static_cast<std::size_t>(h.arm)], h.T_object_tcp);
  m.check_environment = true;
  ++stats_.collision_checks;
  if (checkCollision(*problem_.world, data_, q, {m}).collision) return false;
  h.q_lift = q;
  return true;
}

std::vector<HandHold> GraphBuilder::handHolds(const Place& place, const std::vector<ReachableGrasp>& reach) {
  std::vector<HandHold> out;
  for (const ReachableGrasp& r : reach) {
    HandHold h;
    h.arm = static_cast<int>(&robot_.armNamed(r.arm) - robot_.arms().data());
    h.grasp = r.grasp;
    h.flipped = r.flipped;
    const Grasp& g = grasps_[static_cast<std::size_t>(h.grasp)];
    h.T_object_tcp = h.flipped ? g.flippedTcp() : g.T_object_tcp;
    h.q_grasp = r.q_grasp;
    h.q_pre = r.q_pre_grasp;
    h.q_open = r.q_grasp;
    for (int v : robot_.groups()[*robot_.arms()[static_cast<std::size_t>(h.arm)].hand].variables)
      h.q_open[v] = h.q_pre[v];
    if (place.kind == PlaceKind::kAir) {
      // Held in the air it must clear the cell too (at a placement it touches its support).
      geometry::MovableObject m =
          heldObject(*problem_.object, geometry_, hands_[static_cast<std::size_t>(h.arm)], h.T_object_tcp);
      m.check_environment = true;
      ++stats_.collision_checks;
      if (checkCollision(*problem_.world, data_, h.q_grasp, {m}).collision) continue;
      h.q_lift = h.q_grasp;
    } else if (!lifted(place, h)) {
      continue;  // cannot take it off (or put it on) its support from here
    }
    out.push_back(std::move(h));
  }
  return out;
}

// Both hands on the object at once, each with one of its holds there: the chest where both have
// it, and the two arms, the hands and the object free of each other and (in the air) of the cell.
bool GraphBuilder::bothFree(const Place& place, const HandHold& a, const HandHold& b) {
  const std::vector<int>& chest = robot_.arms().front().base_variables;
  if (std::any_of(chest.begin(), chest.end(), [&](int v) { return std::abs(a.q_grasp[v] - b.q_grasp[v]) > 1e-9; }))
    return false;  // the chest turned differently for each
  const Config both = withArm(a.q_grasp, b.q_grasp, b.arm);
  geometry::MovableObject m =
      heldObject(*problem_.object, geometry_, hands_[static_cast<std::size_t>(a.arm)], a.T_object_tcp);
  const auto& more = hands_[static_cast<std::size_t>(b.arm)].links;
  m.touching_links.insert(m.touching_links.end(), more.begin(), more.end());
  m.check_environment = place.kind == PlaceKind::kAir;
  ++stats_.collision_checks;
  return !checkCollision(*problem_.world, data_, both, {m}).collision;
}

GraphBuilder::HandPairs GraphBuilder::pairs(const Place& place, const std::vector<HandHold>& hands) {
  HandPairs out;
  if (hands_.size() < 2) return out;
  std::vector<const HandHold*> first, second;
  for (const HandHold& h : hands) (h.arm == 0 ? first : second).push_back(&h);
  const std::size_t total = first.size() * second.size();
  if (total == 0) return out;
  // Tried in an order drawn from the task's seed (spread over the grasps of both hands), up to a
  // budget of checks, until pairs_per_place are found.
  std::vector<std::size_t> order(total);
  for (std::size_t i = 0; i < total; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng_);
  const std::size_t budget = std::min(total, 16 * options_.pairs_per_place);
  for (std::size_t n = 0; n < budget && out.size() < options_.pairs_per_place; ++n) {
    const HandHold& a = *first[order[n] % first.size()];
    const HandHold& b = *second[order[n] / first.size()];
    if (!bothFree(place, a, b)) continue;
    if (std::any_of(out.begin(), out.end(),
                    [&](const auto& p) { return key(p.first) == key(a) && key(p.second) == key(b); }))
      continue;
    out.emplace_back(a, b);
  }
  return out;
}

std::optional<int> GraphBuilder::pairOf(const HandHold& a, const HandHold& b) const {
  const auto it = pair_index_.find({std::min(a.grasp, b.grasp), std::max(a.grasp, b.grasp)});
  if (it == pair_index_.end()) return std::nullopt;
  return it->second;
}

int GraphBuilder::carryKey(const HandHold& a, const HandHold& b) const {
  // After every one-hand key (grasp, arm, fingers), so the two never meet.
  const int base = static_cast<int>(grasps_.size() * hands_.size() * 2);
  const int pair = *pairOf(a, b);
  const int first_on_a = problem_.grasp_pairs[static_cast<std::size_t>(pair)].first == a.grasp ? 1 : 0;
  return base + ((pair * 2 + first_on_a) * 2 + (a.flipped ? 1 : 0)) * 2 + (b.flipped ? 1 : 0);
}

// The grasp pairs, best first, that the first arm and the second take here together, each way
// round (either arm at either grasp), until carry_pairs_per_place are found: first those the hands
// hold it with where it starts (a carry from there with no re-grasp), then the others.
GraphBuilder::HandPairs GraphBuilder::carryPairs(const Place& place, const std::vector<HandHold>& hands) {
  HandPairs out;
  if (hands_.size() < 2 || place.kind == PlaceKind::kAir) return out;
  std::map<std::pair<int, int>, std::vector<const HandHold*>> by_grasp;  // (arm, grasp)
  for (const HandHold& h : hands) by_grasp[{h.arm, h.grasp}].push_back(&h);
  const auto with = [&](int arm, int grasp) {
    const auto it = by_grasp.find({arm, grasp});
    return it == by_grasp.end() ? std::vector<const HandHold*>{} : it->second;
  };
  std::set<int> taken;
  const auto take = [&](bool from_start) {
    for (const GraspPair& pair : problem_.grasp_pairs) {
      for (const auto& [g0, g1] : {std::pair{pair.first, pair.second}, std::pair{pair.second, pair.first}}) {
        bool found = false;
        for (const HandHold* a : with(0, g0)) {
          for (const HandHold* b : with(1, g1)) {
            if (out.size() >= options_.carry_pairs_per_place) return;
            const int k = carryKey(*a, *b);
            if (found) break;
            if (taken.count(k) || from_start != (initial_keys_.count(k) > 0) || !bothFree(place, *a, *b)) continue;
            out.emplace_back(*a, *b);
            taken.insert(k);
            found = true;
          }
        }
      }
    }
  };
  if (place.kind != PlaceKind::kInitial) take(true);
  take(false);
  return out;
}

std::vector<int> GraphBuilder::keysOf(const Place& place, const std::vector<HandHold>& hands, const HandPairs& both,
                                      const HandPairs& carry) const {
  std::set<int> keys;
  if (place.kind == PlaceKind::kAir) {
    for (const auto& [a, b] : both) keys.insert(key(a)), keys.insert(key(b));
  } else {
    for (const HandHold& h : hands) keys.insert(key(h));
  }
  for (const auto& [a, b] : carry) keys.insert(carryKey(a, b));
  return {keys.begin(), keys.end()};
}

// --- legs ------------------------------------------------------------------------------------
Leg GraphBuilder::held(StepKind kind, int arm, const Config& from, const Config& to, LegObject object,
                       const HandHold& holder, int touching, PlaceId place, bool straight) const {
  Leg l;
  l.kind = kind;
  l.arm = arm;
  l.from = from;
  l.to = to;
  l.object = object;
  l.holder = holder.arm;
  l.T_object_tcp = holder.T_object_tcp;
  l.touching = touching;
  l.place = place;
  l.straight = straight;
  l.grasp = holder.grasp;
  return l;
}

Leg GraphBuilder::heldByBoth(StepKind kind, const Config& from, const Config& to, LegObject object, const Hold& hold,
                             PlaceId place, bool straight) const {
  const HandHold& a = hold.hands[0];
  const HandHold& b = hold.hands[1];
  Leg l = held(kind, -1, from, to, object, a, b.arm, place, straight);
  l.other_grasp = b.grasp;
  l.T_object_other_tcp = b.T_object_tcp;
  return l;
}

Config GraphBuilder::lifted(const Hold& hold) const {
  return withArm(hold.hands[0].q_lift, hold.hands[1].q_lift, hold.hands[1].arm);
}

// Both arms to their pre-grasps, in along their approaches together, and both hands close.
std::vector<Leg> GraphBuilder::bimanualPickLegs(const Hold& hold) const {
  const HandHold& a = hold.hands[0];
  const HandHold& b = hold.hands[1];
  Leg transit;
  transit.arm = -1;
  transit.from = problem_.home;
  transit.to = withArm(a.q_pre, b.q_pre, b.arm);
  transit.place = hold.place;
  transit.grasp = a.grasp;
  transit.other_grasp = b.grasp;
  Leg approach = transit;
  approach.kind = StepKind::kApproach;
  approach.from = transit.to;
  approach.to = withArm(a.q_open, b.q_open, b.arm);
  approach.straight = true;
  return {transit, approach,
          heldByBoth(StepKind::kGrasp, approach.to, hold.q, LegObject::kHeldLoose, hold, hold.place, true)};
}

// Both hands open, back off along their approaches together, and the robot goes home.
std::vector<Leg> GraphBuilder::bimanualPlaceLegs(const Hold& hold) const {
  const HandHold& a = hold.hands[0];
  const HandHold& b = hold.hands[1];
  Leg release = heldByBoth(StepKind::kRelease, hold.q, withArm(a.q_open, b.q_open, b.arm), LegObject::kHeldLoose, hold,
                           hold.place, true);
  Leg retreat;
  retreat.kind = StepKind::kRetreat;
  retreat.arm = -1;
  retreat.from = release.to;
  retreat.to = withArm(a.q_pre, b.q_pre, b.arm);
  retreat.place = hold.place;
  retreat.straight = true;
  retreat.grasp = a.grasp;
  retreat.other_grasp = b.grasp;
  Leg home = retreat;
  home.kind = StepKind::kTransit;
  home.from = retreat.to;
  home.to = problem_.home;
  home.straight = false;
  return {release, retreat, home};
}

std::vector<Leg> GraphBuilder::pickLegs(const Config& from, const Hold& hold, PlaceId place) const {
  const HandHold& h = hold.hands.front();
  Leg transit;
  // Named after the arm that moves, or "both" when the other one (or the chest) moves on the way.
  transit.arm = withArm(from, h.q_pre, h.arm).isApprox(h.q_pre) ? h.arm : -1;
  transit.from = from;
  transit.to = h.q_pre;
  transit.place = place;
  transit.grasp = h.grasp;
  Leg approach = transit;
  approach.kind = StepKind::kApproach;
  approach.arm = h.arm;
  approach.from = h.q_pre;
  approach.to = h.q_open;
  approach.straight = true;
  return {transit, approach,
          held(StepKind::kGrasp, h.arm, h.q_open, h.q_grasp, LegObject::kHeldLoose, h, -1, place, true)};
}

std::vector<Leg> GraphBuilder::releaseLegs(const Hold& hold, PlaceId place) const {
  const HandHold& h = hold.hands.front();
  Leg retreat;
  retreat.kind = StepKind::kRetreat;
  retreat.arm = h.arm;
  retreat.from = h.q_open;
  retreat.to = h.q_pre;
  retreat.place = place;
  retreat.straight = true;
  retreat.grasp = h.grasp;
  return {held(StepKind::kRelease, h.arm, h.q_grasp, h.q_open, LegObject::kHeldLoose, h, -1, place, true), retreat};
}

void GraphBuilder::addEdge(HoldId from, HoldId to, EdgeKind kind, std::vector<Leg> legs, int regrasps) {
  Edge e;
  e.from = from;
  e.to = to;
  e.kind = kind;
  e.legs = std::move(legs);
  e.regrasps = regrasps;
  e.seconds = estimateSeconds(e);
  graph_.addEdge(std::move(e));
}

// --- holds and their edges -----------------------------------------------------------------
// Carries between a new hold and each of `same` (held the same way at the other places), never
// into the initial place nor out of a target; then the new hold is one of them.
void GraphBuilder::carriesWith(HoldId id, std::vector<HoldId>& same, const std::function<void(HoldId, HoldId)>& carry) {
  const PlaceKind kind = graph_.place(graph_.hold(id).place).kind;
  for (HoldId other : same) {
    const PlaceKind ko = graph_.place(graph_.hold(other).place).kind;
    if (kind != PlaceKind::kTarget && ko != PlaceKind::kInitial) carry(id, other);
    if (ko != PlaceKind::kTarget && kind != PlaceKind::kInitial) carry(other, id);
  }
  same.push_back(id);
}

HoldId GraphBuilder::addOneHand(PlaceId pid, const HandHold& hand) {
  const HoldId id = graph_.addHold({pid, {hand}, hand.q_grasp, std::nullopt});
  const Hold& h = graph_.hold(id);
  const PlaceKind kind = graph_.place(pid).kind;
  const int k = key(hand);
  // An object only both hands carry is never carried from here or to here by this hand alone:
  // its grasp does not join the start to a target.
  const bool carries = problem_.hands.hands != Hands::kBoth;
  if (kind == PlaceKind::kInitial) {
    addEdge(ManipulationGraph::kStart, id, EdgeKind::kPick, pickLegs(problem_.home, h, pid), 0);
    if (carries) initial_keys_.insert(k);
  }
  if (kind == PlaceKind::kTarget) {
    std::vector<Leg> legs = releaseLegs(h, pid);
    Leg home = legs.back();
    home.kind = StepKind::kTransit;
    home.arm = withArm(hand.q_pre, problem_.home, hand.arm).isApprox(problem_.home) ? hand.arm : -1;
    home.from = hand.q_pre;
    home.to = problem_.home;
    home.straight = false;
    legs.push_back(home);
    addEdge(id, ManipulationGraph::kEnd, EdgeKind::kPlace, legs, 0);
    if (carries) target_keys_.insert(k);
  }
  // Transfers: the same grasp carried to or from every other place (lifted, carried, lowered).
  const auto carry = [&](HoldId a, HoldId b) {
    const HandHold& ha = graph_.hold(a).hands.front();
    const HandHold& hb = graph_.hold(b).hands.front();
    const PlaceId pa = graph_.hold(a).place, pb = graph_.hold(b).place;
    addEdge(a, b, EdgeKind::kTransfer,
            {held(StepKind::kTransfer, ha.arm, ha.q_grasp, ha.q_lift, LegObject::kHeldLoose, ha, -1, pa, true),
             held(StepKind::kTransfer, ha.arm, ha.q_lift, hb.q_lift, LegObject::kHeld, ha, -1, pa, false),
             held(StepKind::kTransfer, ha.arm, hb.q_lift, hb.q_grasp, LegObject::kHeldLoose, hb, -1, pb, true)},
            0);
  };
  carriesWith(id, by_key_[k], carry);
  // Re-grasps where it rests: put down, the hand(s) move, taken again (not at a target: it is there).
  if (kind != PlaceKind::kTarget) {
    for (HoldId other : one_hand_[pid]) {
      for (const auto& [a, b] : {std::pair{id, other}, std::pair{other, id}}) {
        std::vector<Leg> legs = releaseLegs(graph_.hold(a), pid);
        for (Leg& l : pickLegs(graph_.hold(a).hands.front().q_pre, graph_.hold(b), pid)) legs.push_back(l);
        addEdge(a, b, EdgeKind::kRegrasp, legs, 1);
      }
    }
  }
  one_hand_[pid].push_back(id);
  // Hand-overs with the air holds that hold it with this grasp.
  for (const auto& [air, hand_index] : air_by_key_[k]) {
    if (kind != PlaceKind::kTarget) addHandoverIn(id, air, hand_index);
    if (kind != PlaceKind::kInitial) addHandoverOut(air, id, hand_index);
  }
  return id;
}

// Both hands on the object where it rests: from either hand's hold the other hand comes and takes
// it too (one re-grasp), and from both either hand lets go (none): a change of hands at a place.
HoldId GraphBuilder::addBothAtPlacement(PlaceId pid, const HandHold& a, const HandHold& b, HoldId ha, HoldId hb,
                                        std::optional<int> pair) {
  const Config q = withArm(a.q_grasp, b.q_grasp, b.arm);
  const HoldId both = graph_.addHold({pid, {a, b}, q, pair});
  for (const auto& [stay, come, from] : {std::tuple{&a, &b, ha}, std::tuple{&b, &a, hb}}) {
    const Config base = graph_.hold(from).q;
    Leg transit = held(StepKind::kTransit, come->arm, base, withArm(base, come->q_pre, come->arm),
                       LegObject::kHeldLoose, *stay, -1, pid, false);
    Leg approach = held(StepKind::kApproach, come->arm, transit.to, withArm(base, come->q_open, come->arm),
                        LegObject::kHeldLoose, *stay, come->arm, pid, true);
    Leg close = held(StepKind::kHandover, -1, approach.to, q, LegObject::kHeldLoose, *stay, come->arm, pid, true);
    approach.grasp = transit.grasp = close.grasp = come->grasp;
    close.other_grasp = stay->grasp;
    addEdge(from, both, EdgeKind::kJoin, {transit, approach, close}, 1);
  }
  for (const auto& [go, keep, to] : {std::tuple{&a, &b, hb}, std::tuple{&b, &a, ha}}) {
    Leg release = held(StepKind::kRelease, go->arm, q, withArm(q, go->q_open, go->arm), LegObject::kHeldLoose, *keep,
                       go->arm, pid, true);
    Leg retreat = held(StepKind::kRetreat, go->arm, release.to, withArm(q, go->q_pre, go->arm), LegObject::kHeldLoose,
                       *keep, go->arm, pid, true);
    Leg home =
        held(StepKind::kTransit, go->arm, retreat.to, graph_.hold(to).q, LegObject::kHeldLoose, *keep, -1, pid, false);
    release.grasp = retreat.grasp = go->grasp;
    release.other_grasp = keep->grasp;
    if (!withArm(retreat.to, problem_.home, go->arm).isApprox(graph_.hold(to).q, 1e-9)) continue;
    addEdge(both, to, EdgeKind::kLeave, {release, retreat, home}, 0);
  }
  return both;
}

// Taken with both hands at once where it starts, let go of with both at a target, and carried
// with both (lifted, carried, lowered on the closed chain of the pair) to and from every other
// place where the same two hands hold it the same way.
void GraphBuilder::addCarryEdges(HoldId id) {
  const Hold& hold = graph_.hold(id);
  const PlaceKind kind = graph_.place(hold.place).kind;
  const int k = carryKey(hold.hands[0], hold.hands[1]);
  if (kind == PlaceKind::kInitial) {
    addEdge(ManipulationGraph::kStart, id, EdgeKind::kBimanualPick, bimanualPickLegs(hold), 0);
    initial_keys_.insert(k);
  }
  if (kind == PlaceKind::kTarget) {
    addEdge(id, ManipulationGraph::kEnd, EdgeKind::kBimanualPlace, bimanualPlaceLegs(hold), 0);
    target_keys_.insert(k);
  }
  const auto carry = [&](HoldId from, HoldId to) {
    const Hold& a = graph_.hold(from);
    const Hold& b = graph_.hold(to);
    addEdge(from, to, EdgeKind::kBimanualCarry,
            {heldByBoth(StepKind::kTransfer, a.q, lifted(a), LegObject::kHeldLoose, a, a.place, true),
             heldByBoth(StepKind::kTransfer, lifted(a), lifted(b), LegObject::kHeld, a, a.place, false),
             heldByBoth(StepKind::kTransfer, lifted(b), b.q, LegObject::kHeldLoose, b, b.place, true)},
            0);
  };
  carriesWith(id, carry_by_key_[k], carry);
}

void GraphBuilder::addBothInAir(PlaceId pid, const HandHold& a, const HandHold& b) {
  const HoldId air = graph_.addHold({pid, {a, b}, withArm(a.q_grasp, b.q_grasp, b.arm), std::nullopt});
  for (int hand = 0; hand < 2; ++hand) {
    const int k = key(hand == 0 ? a : b);
    air_by_key_[k].push_back({air, hand});
    for (HoldId one : by_key_[k]) {
      const PlaceKind kind = graph_.place(graph_.hold(one).place).kind;
      if (kind != PlaceKind::kTarget) addHandoverIn(one, air, hand);
      if (kind != PlaceKind::kInitial) addHandoverOut(air, one, hand);
    }
  }
}

// From a one-hand hold at a place to both hands in the air: lifted, carried to the hand-over pose,
// and the other hand comes and closes on it (the re-grasp).
void GraphBuilder::addHandoverIn(HoldId from, HoldId air, int giving) {
  const Hold& one = graph_.hold(from);
  const Hold& both = graph_.hold(air);
  const HandHold& h = one.hands.front();
  const HandHold& give = both.hands[static_cast<std::size_t>(giving)];
  const HandHold& take = both.hands[static_cast<std::size_t>(1 - giving)];
  const PlaceId pid = one.place, air_place = both.place;
  const Config at = give.q_grasp;  // the giving arm there, the other at home
  std::vector<Leg> legs{held(StepKind::kTransfer, h.arm, h.q_grasp, h.q_lift, LegObject::kHeldLoose, h, -1, pid, true),
                        held(StepKind::kTransfer, h.arm, h.q_lift, at, LegObject::kHeld, give, -1, air_place, false),
                        held(StepKind::kTransit, take.arm, at, withArm(at, take.q_pre, take.arm), LegObject::kHeld,
                             give, -1, air_place, false),
                        held(StepKind::kApproach, take.arm, withArm(at, take.q_pre, take.arm),
                             withArm(at, take.q_open, take.arm), LegObject::kHeld, give, take.arm, air_place, true),
                        held(StepKind::kHandover, -1, withArm(at, take.q_open, take.arm), both.q, LegObject::kHeld,
                             give, take.arm, air_place, true)};
  for (std::size_t k = 2; k < legs.size(); ++k) legs[k].grasp = take.grasp;
  legs.back().other_grasp = give.grasp;
  addEdge(from, air, EdgeKind::kHandoverIn, legs, 1);
}

// From both hands in the air to one hand at a place: the other hand lets go and goes home, the
// keeping hand carries it down and lowers it onto the place.
void GraphBuilder::addHandoverOut(HoldId air, HoldId to, int keeping) {
  const Hold& both = graph_.hold(air);
  const Hold& one = graph_.hold(to);
  const HandHold& keep = both.hands[static_cast<std::size_t>(keeping)];
  const HandHold& go = both.hands[static_cast<std::size_t>(1 - keeping)];
  const HandHold& h = one.hands.front();
  const PlaceId air_place = both.place, pid = one.place;
  const Config opened = withArm(both.q, go.q_open, go.arm), backed = withArm(both.q, go.q_pre, go.arm);
  const Config alone = keep.q_grasp;  // the keeping arm there, the other at home
  std::vector<Leg> legs{
      held(StepKind::kRelease, go.arm, both.q, opened, LegObject::kHeld, keep, go.arm, air_place, true),
      held(StepKind::kRetreat, go.arm, opened, backed, LegObject::kHeld, keep, go.arm, air_place, true),
      held(StepKind::kTransit, go.arm, backed, alone, LegObject::kHeld, keep, -1, air_place, false),
      held(StepKind::kTransfer, keep.arm, alone, h.q_lift, LegObject::kHeld, keep, -1, pid, false),
      held(StepKind::kTransfer, keep.arm, h.q_lift, h.q_grasp, LegObject::kHeldLoose, h, -1, pid, true)};
  for (std::size_t k = 0; k < 3; ++k) legs[k].grasp = go.grasp, legs[k].other_grasp = keep.grasp;
  addEdge(air, to, EdgeKind::kHandoverOut, legs, 0);
}

PlaceId GraphBuilder::addPlace(const Place& place, const std::vector<HandHold>& hands, const HandPairs& both,
                               const HandPairs& carry) {
  const PlaceId pid = graph_.addPlace(place);
  if (place.kind == PlaceKind::kAir) {
    for (const auto& [a, b] : both) addBothInAir(pid, a, b);
  } else {
    std::map<int, HoldId> ids;
    for (const HandHold& h : hands) ids.insert_or_assign(key(h), addOneHand(pid, h));
    std::set<std::pair<int, int>> added;
    for (const auto& [a, b] : carry) {
      addCarryEdges(addBothAtPlacement(pid, a, b, ids.at(key(a)), ids.at(key(b)), pairOf(a, b)));
      added.insert({key(a), key(b)});
    }
    for (const auto& [a, b] : both)
      if (!added.count({key(a), key(b)})) addBothAtPlacement(pid, a, b, ids.at(key(a)), ids.at(key(b)), std::nullopt);
  }
  if (place.kind != PlaceKind::kTarget) {
    const std::vector<int> keys = keysOf(place, hands, both, carry);
    hubs_.push_back(keys);
    for (std::size_t i = 1; i < keys.size(); ++i) parent_[find(keys[i])] = find(keys[0]);
  }
  return pid;
}

int GraphBuilder::find(int k) const {
  auto it = parent_.find(k);
  if (it == parent_.end()) return k;
  if (it->second == k) return k;
  const int root = find(it->second);
  parent_[k] = root;
  return root;
}

// --- what the graph is made of ---------------------------------------------------------------
void GraphBuilder::begin() {
  graph_.addHold({PlaceId(0), {}, problem_.home, std::nullopt});  // the start: at home, the object where it is
  graph_.addHold({PlaceId(0), {}, problem_.home, std::nullopt});  // the end: at home, the object at a target
  Place initial{PlaceKind::kInitial, problem_.initial};
  initial.placement.id = 0;
  std::vector<int> every(grasps_.size());
  for (std::size_t i = 0; i < every.size(); ++i) every[i] = static_cast<int>(i);
  initial_reach_ = reach(every, {initial.placement});
  // The grasps for the places in between: a spread of all and of those the object is taken with.
  std::vector<int> at_initial;
  for (const ReachableGrasp& r : initial_reach_) at_initial.push_back(r.grasp);
  for (int g : spread(every, options_.grasps_per_place)) chosen_.insert(g);
  for (int g : spread(at_initial, options_.grasps_per_place)) chosen_.insert(g);
  for (int g : pairGrasps({&initial_reach_})) chosen_.insert(g);
  std::vector<ReachableGrasp> kept;
  for (const ReachableGrasp& r : initial_reach_)
    if (chosen_.count(r.grasp)) kept.push_back(r);
  const std::vector<HandHold> hands = handHolds(initial, kept);
  initial_ = addPlace(initial, hands, pairs(initial, hands), carryPairs(initial, hands));
  // Given places and poses (beside the sampled ones) are kept whatever they connect.
  std::vector<Sample> given;
  for (const Placement& pl : problem_.intermediates) given.push_back({PlaceKind::kIntermediate, pl});
  for (const Pose& T : problem_.air) given.push_back({PlaceKind::kAir, {-1, "air", 0, 0.0, T}});
  evaluate(given, Keep::kAll);
}

bool GraphBuilder::addTargetBatch() {
  if (!targetsLeft()) return false;
  std::vector<Placement> batch;
  for (; next_target_ < problem_.targets.size() && batch.size() < options_.target_batch; ++next_target_) {
    Placement pl = problem_.targets[next_target_];
    pl.id = static_cast<int>(next_target_);
    batch.push_back(pl);
  }
  stats_.targets_evaluated = static_cast<int>(next_target_);
  std::vector<int> every(grasps_.size());
  for (std::size_t i = 0; i < every.size(); ++i) every[i] = static_cast<int>(i);
  const std::vector<ReachableGrasp> at_targets = reach(every, batch);
  // The grasps kept at the targets: a spread of those reaching there, and of those reaching both
  // there and where the object is (a carry with no re-grasp).
  std::set<int> initial_grasps;
  for (const ReachableGrasp& r : initial_reach_) initial_grasps.insert(r.grasp);
  std::vector<int> there, both;
  for (const ReachableGrasp& r : at_targets) {
    there.push_back(r.grasp);
    if (initial_grasps.count(r.grasp)) both.push_back(r.grasp);
  }
  std::set<int> added;
  for (int g : spread(there, options_.grasps_per_place)) added.insert(g);
  for (int g : spread(both, options_.grasps_per_place)) added.insert(g);
  for (int g : pairGrasps({&initial_reach_, &at_targets})) added.insert(g);
  // Grasps new to the graph are taken where the object is, too (and with both hands, in the
  // pairs they complete there).
  std::vector<ReachableGrasp> initial_more;
  for (const ReachableGrasp& r : initial_reach_)
    if (added.count(r.grasp) && !chosen_.count(r.grasp)) initial_more.push_back(r);
  chosen_.insert(added.begin(), added.end());
  const Place initial = graph_.place(initial_);
  std::vector<int>& hub = hubs_.front();  // the initial place's, the first
  const auto join = [&](int k) {
    hub.push_back(k);
    parent_[find(k)] = find(hub.front());
  };
  const std::vector<HandHold> more = handHolds(initial, initial_more);
  for (const HandHold& h : more) join(key(h)), addOneHand(initial_, h);
  if (!more.empty()) {
    std::vector<HandHold> hands;
    std::map<int, HoldId> ids;
    for (HoldId id : one_hand_[initial_])
      hands.push_back(graph_.hold(id).hands.front()), ids.insert_or_assign(key(hands.back()), id);
    for (const auto& [a, b] : carryPairs(initial, hands)) {
      const int k = carryKey(a, b);
      if (initial_keys_.count(k)) continue;  // there already
      addCarryEdges(addBothAtPlacement(initial_, a, b, ids.at(key(a)), ids.at(key(b)), pairOf(a, b)));
      join(k);
    }
  }
  for (const Placement& pl : batch) {
    std::vector<ReachableGrasp> mine;
    for (const ReachableGrasp& r : at_targets)
      if (r.placement == pl.id && chosen_.count(r.grasp)) mine.push_back(r);
    const Place place{PlaceKind::kTarget, pl};
    const std::vector<HandHold> hands = handHolds(place, mine);
    addPlace(place, hands, pairs(place, hands), carryPairs(place, hands));
  }
  return true;
}

std::vector<GraphBuilder::Sample> GraphBuilder::draw(int places, int airs) {
  std::vector<Sample> out;
  for (int i = 0; i < places && problem_.sample_place && stats_.places_sampled < options_.place_samples; ++i) {
    ++stats_.places_sampled;
    if (auto pl = problem_.sample_place(rng_)) {
      pl->id = 1000 + stats_.places_sampled;  // sampled places are numbered after the target's candidates
      out.push_back({PlaceKind::kIntermediate, *pl});
    }
  }
  for (int i = 0; i < airs && problem_.handover_region && stats_.air_sampled < options_.air_samples; ++i) {
    ++stats_.air_sampled;
    const Eigen::AlignedBox3d& box = *problem_.handover_region;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Pose T = Pose::Identity();
    T.linear() = randomRotation(rng_).toRotationMatrix();
    for (int a = 0; a < 3; ++a) T.translation()[a] = box.min()[a] + u(rng_) * (box.max()[a] - box.min()[a]);
    // Clear of the cell with a margin before any arm is tried there.
    Pose T_check = T;
    const geometry::MovableObject probe{problem_.object->name, hull_, std::nullopt, T_check, {}, true};
    if (geometry::collidesWithEnvironment(*problem_.world, probe)) continue;
    out.push_back({PlaceKind::kAir, {-1, "air", 0, 0.0, T}});
  }
  return out;
}

bool GraphBuilder::samplesLeft() const {
  return (problem_.sample_place && stats_.places_sampled < options_.place_samples) ||
         (problem_.handover_region && stats_.air_sampled < options_.air_samples);
}

int GraphBuilder::evaluate(const std::vector<Sample>& samples, Keep keep) {
  std::vector<Placement> places;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    places.push_back(samples[i].placement);
    places.back().id = static_cast<int>(i);
  }
  const std::vector<int> grasps(chosen_.begin(), chosen_.end());
  const std::vector<ReachableGrasp> all = reach(grasps, places);
  int kept = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::vector<ReachableGrasp> mine;
    for (ReachableGrasp r : all)
      if (r.placement == static_cast<int>(i)) r.placement = samples[i].placement.id, mine.push_back(r);
    const Place place{samples[i].kind, samples[i].placement};
    const std::vector<HandHold> hands = handHolds(place, mine);
    const auto both = pairs(place, hands);
    const auto carry = carryPairs(place, hands);
    const std::vector<int> keys = keysOf(place, hands, both, carry);
    bool wanted = keep == Keep::kAll;
    if (keys.size() >= 2 && keep == Keep::kConnecting) {
      const int need = neededRegrasps();
      if (need < kUnreachable) {
        wanted = neededRegrasps(&keys) < need;
      } else {  // still apart: a place that joins grasps not joined yet
        std::set<int> roots;
        for (int k : keys) roots.insert(find(k));
        wanted = roots.size() >= 2;
      }
    } else if (keys.size() >= 2 && keep == Keep::kAlternatives) {
      std::set<int> start_roots;
      for (int k : initial_keys_) start_roots.insert(find(k));
      wanted = std::any_of(keys.begin(), keys.end(), [&](int k) { return start_roots.count(find(k)) > 0; });
    }
    if (!wanted) continue;
    addPlace(place, hands, both, carry);
    ++kept;
    if (place.kind == PlaceKind::kAir)
      ++stats_.air_kept;
    else
      ++stats_.places_kept;
  }
  return kept;
}

void GraphBuilder::sample(const Deadline& deadline, int after_connection) {
  int after = 0;
  while (!deadline.passed() && samplesLeft()) {
    const int need = neededRegrasps();
    if (need <= 1) return;  // a direct carry, or one re-grasp: no sample can do better
    if (need < kUnreachable && after >= after_connection) return;
    const std::vector<Sample> batch = draw(8, 4);
    evaluate(batch, Keep::kConnecting);
    if (need < kUnreachable) after += static_cast<int>(batch.size());
  }
}

void GraphBuilder::sampleAlternatives(const Deadline& deadline, int count) {
  for (int kept = 0; kept < count && !deadline.passed() && samplesLeft();)
    kept += evaluate(draw(8, 4), Keep::kAlternatives);
}

int GraphBuilder::neededRegrasps(const std::vector<int>* extra) const {
  if (initial_keys_.empty() || target_keys_.empty()) return kUnreachable;
  std::map<int, int> dist;
  for (int k : initial_keys_) dist[k] = 0;
  const auto at = [&](int k) {
    const auto it = dist.find(k);
    return it == dist.end() ? kUnreachable : it->second;
  };
  const std::size_t hubs = hubs_.size() + (extra ? 1 : 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t h = 0; h < hubs; ++h) {
      const std::vector<int>& hub = h < hubs_.size() ? hubs_[h] : *extra;
      int best = kUnreachable;
      for (int k : hub) best = std::min(best, at(k));
      if (best >= kUnreachable) continue;
      for (int k : hub) {
        if (at(k) > best + 1) {
          dist[k] = best + 1;
          changed = true;
        }
      }
    }
  }
  int need = kUnreachable;
  for (int k : target_keys_) need = std::min(need, at(k));
  return need;
}

bool GraphBuilder::holdsAt(PlaceKind kind) const { return !armsAt(kind).empty(); }

bool GraphBuilder::bimanualAt(PlaceKind kind) const {
  for (const auto& [k, holds] : carry_by_key_)
    for (HoldId h : holds)
      if (graph_.place(graph_.hold(h).place).kind == kind) return true;
  return false;
}

std::set<int> GraphBuilder::armsAt(PlaceKind kind) const {
  std::set<int> arms;
  for (std::size_t i = 2; i < graph_.holdCount(); ++i) {
    const Hold& h = graph_.hold(HoldId(static_cast<std::uint32_t>(i)));
    if (graph_.place(h.place).kind == kind)
      for (const HandHold& hand : h.hands) arms.insert(hand.arm);
  }
  return arms;
}

}  // namespace cellplan::planning

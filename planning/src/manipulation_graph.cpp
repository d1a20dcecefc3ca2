#include "planning/manipulation_graph.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <sstream>
#include <thread>

#include "geometry/arm_ik.h"
#include "planning/grasp_reachability.h"
#include "planning/motion_planner.h"

namespace cellplan::planning {
namespace {

using Clock = std::chrono::steady_clock;
using geometry::Pose;
using Config = Eigen::VectorXd;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// What the search ranks by: re-grasps first, then motion time.
struct Cost {
  int regrasps = 0;
  double seconds = 0.0;
  bool operator<(const Cost& o) const { return regrasps != o.regrasps ? regrasps < o.regrasps : seconds < o.seconds; }
  Cost operator+(const Cost& o) const { return {regrasps + o.regrasps, seconds + o.seconds}; }
};

// Joint speed for the search's time estimates (the HiroNX's slowest arm joint, with margin).
constexpr double kEstimateSpeed = 0.5;     // rad/s
constexpr double kHandAction = 0.5;        // s to open or close a hand

struct Place {
  PlaceKind kind;
  Placement placement;  // for the air: T_world_object and id -1
};

// One hand holding the object at a place with one grasp.
struct Hold {
  int place = 0;
  int grasp = 0;  // index into the problem's grasps
  bool flipped = false;
  int arm = 0;    // index into the robot's arms
  Pose T_object_tcp;
  Config q_grasp, q_open, q_pre, q_lift;  // closed on it; opened; backed off along the approach; lifted
};

// The motion pieces of an edge, each becoming a plan step.
struct Leg {
  StepKind kind;
  int arm;                      // the arm that moves or acts (-1: both)
  Config from, to;
  enum class Object { kResting, kHeld, kHeldLoose } object;  // resting at a place; held (env checked); held, leaving or reaching its support
  int holder = -1;              // hold whose arm holds it (kHeld*)
  int second = -1;              // the other hand's hold touching it (a hand-over)
  int place = 0;                // where it rests (kResting)
  bool straight = false;        // must be the straight line (approach, retreat, lift, grasp)
};

enum class EdgeKind { kPick, kTransfer, kRegrasp, kToAir, kHandover, kFromAir, kPlace };

struct Edge {
  int from = 0, to = 0;  // states
  EdgeKind kind;
  std::vector<Leg> legs;
  Cost estimate;
  enum class Status { kUnknown, kValid, kInvalid } status = Status::kUnknown;
  std::vector<std::vector<Config>> paths;  // one per leg, once planned
};

double estimateSeconds(const Config& a, const Config& b) { return (a - b).cwiseAbs().maxCoeff() / kEstimateSpeed; }

class GraphPlanner {
 public:
  GraphPlanner(const ManipulationProblem& p, const ManipulationOptions& o)
      : p_(p), o_(o), robot_(p.world->robot()), geometry_(collisionGeometry(*p.object)), motion_(*p.world), start_(Clock::now()) {
    for (const auto& arm : robot_.arms()) {
      hands_.push_back(handModel(robot_, arm));
      arm_variables_.push_back(robot_.groups()[arm.group].variables);
    }
  }

  ManipulationResult run() {
    ManipulationResult result;
    auto t = Clock::now();
    buildPlaces();
    buildHolds();
    buildEdges();
    result.stats.seconds_nodes = since(t);
    result.stats.nodes = static_cast<int>(stateCount());
    result.stats.edges = static_cast<int>(edges_.size());
    result.stats.component_nodes.assign(kComponents, 0);
    for (const Hold& h : holds_) ++result.stats.component_nodes[componentOf(h)];

    if (!std::any_of(holds_.begin(), holds_.end(), [&](const Hold& h) { return places_[h.place].kind == PlaceKind::kInitial; })) {
      result.reason = "no hand reaches the object where it is (no collision-free grasp at the initial pose)";
      return finish(result);
    }
    if (!std::any_of(holds_.begin(), holds_.end(), [&](const Hold& h) { return places_[h.place].kind == PlaceKind::kTarget; })) {
      result.reason = p_.targets.empty() ? "no target placement" : "no hand reaches the object at any of the " +
                                                                    std::to_string(p_.targets.size()) + " target placements";
      return finish(result);
    }
    std::optional<std::vector<int>> path = o_.mode == SearchMode::kFewestRegrasps ? lazyShortestPath(result.stats)
                                           : o_.mode == SearchMode::kDepthFirst   ? depthFirst(result.stats)
                                                                                  : exhaustive(result.stats);
    if (!path) {
      result.reason = timedOut() ? "no plan within the time limit of " + std::to_string(o_.time_limit) + " s"
                                 : "the graph does not connect the object's place to a target (every path needs a motion "
                                   "the planner could not find)";
      return finish(result);
    }
    result.stats.regrasps_before_merge = regrasps(*path);
    if (o_.mode == SearchMode::kDepthFirst) {
      t = Clock::now();
      merge(*path, result.stats);
      result.stats.seconds_merge = since(t);
    }
    result.found = true;
    result.stats.regrasps = regrasps(*path);
    assemble(*path, result);
    const ManipulationStats& st = result.stats;
    result.plan.stats = {{"regrasps", st.regrasps}, {"regrasps_before_merge", st.regrasps_before_merge},
                         {"graph_states", st.nodes}, {"graph_edges", st.edges}, {"edges_planned", st.edges_planned},
                         {"edges_failed", st.edges_failed}, {"searches", st.searches},
                         {"seconds_nodes", st.seconds_nodes}, {"seconds_search", st.seconds_search},
                         {"seconds_edges", st.seconds_edges}, {"seconds_merge", st.seconds_merge},
                         {"collision_checks", checks_}};
    return finish(result, *path);
  }

 private:
  bool timedOut() const { return since(start_) > o_.time_limit; }

  ManipulationResult& finish(ManipulationResult& r, const std::vector<int>& solution = {}) {
    r.stats.collision_checks = checks_;
    r.graphviz = graphviz(r, solution);
    return r;
  }

  // --- nodes -------------------------------------------------------------------------------
  void buildPlaces() {
    places_.push_back({PlaceKind::kInitial, p_.initial});
    for (const auto& pl : p_.intermediates) places_.push_back({PlaceKind::kIntermediate, pl});
    for (const auto& pose : p_.air) places_.push_back({PlaceKind::kAir, {-1, "air", 0, 0.0, pose}});
    for (const auto& pl : p_.targets) places_.push_back({PlaceKind::kTarget, pl});
  }

  // The grasps the graph uses. A transfer keeps its grasp from end to end, so what matters are
  // the grasps that take the object where it is and that put it where it goes: those are found
  // over every grasp at the initial and target places, and up to grasps_per_place of each (spread
  // over them) join a spread of the rest; the other places are then tried with this one set.
  void buildHolds() {
    std::vector<Grasp> all = p_.grasps;
    for (std::size_t i = 0; i < all.size(); ++i) all[i].id = static_cast<int>(i);  // indices; ids mapped back in the plan
    std::vector<Placement> ends, middles;
    for (std::size_t i = 0; i < places_.size(); ++i) {
      Placement pl = places_[i].placement;
      pl.id = static_cast<int>(i);
      const PlaceKind k = places_[i].kind;
      (k == PlaceKind::kInitial || k == PlaceKind::kTarget ? ends : middles).push_back(pl);
    }
    GraspReachRequest request;
    request.seed = p_.home;
    const std::vector<ReachableGrasp> at_ends = reachableInParallel(all, ends, request);
    std::set<int> chosen;
    for (PlaceKind kind : {PlaceKind::kInitial, PlaceKind::kTarget}) {
      std::vector<int> ids;
      for (const ReachableGrasp& r : at_ends)
        if (places_[static_cast<std::size_t>(r.placement)].kind == kind) ids.push_back(r.grasp);
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      const double step = std::max(1.0, static_cast<double>(ids.size()) / static_cast<double>(o_.grasps_per_place));
      for (double k = 0; k < static_cast<double>(ids.size()); k += step) chosen.insert(ids[static_cast<std::size_t>(k)]);
    }
    const double step = std::max(1.0, static_cast<double>(all.size()) / static_cast<double>(o_.grasps_per_place));
    for (double k = 0; k < static_cast<double>(all.size()); k += step) chosen.insert(static_cast<int>(k));
    std::vector<Grasp> graph_grasps;
    for (int g : chosen) graph_grasps.push_back(all[static_cast<std::size_t>(g)]);

    std::vector<ReachableGrasp> reachable;
    for (const ReachableGrasp& r : at_ends)
      if (chosen.count(r.grasp)) reachable.push_back(r);
    for (const ReachableGrasp& r : reachableInParallel(graph_grasps, middles, request)) reachable.push_back(r);

    geometry::CollisionData data(*p_.world);
    for (const ReachableGrasp& r : reachable) {
      Hold h;
      h.place = r.placement;
      h.grasp = r.grasp;
      h.flipped = r.flipped;
      h.arm = armIndex(r.arm);
      const Grasp& g = p_.grasps[static_cast<std::size_t>(h.grasp)];
      h.T_object_tcp = h.flipped ? g.flippedTcp() : g.T_object_tcp;
      h.q_grasp = r.q_grasp;
      h.q_pre = r.q_pre_grasp;
      h.q_open = r.q_grasp;
      setHand(h.arm, handOf(h.q_pre, h.arm), h.q_open);
      if (places_[h.place].kind == PlaceKind::kAir) {
        h.q_lift = h.q_grasp;
      } else if (!lifted(h, data)) {
        continue;  // cannot take it off (or put it on) its support from here
      }
      holds_.push_back(std::move(h));
    }
  }

  // reachableGrasps over the places split between the machine's cores (each thread with its own
  // collision workspace, the world shared read-only); the order of the result is kept.
  std::vector<ReachableGrasp> reachableInParallel(const std::vector<Grasp>& grasps, const std::vector<Placement>& places,
                                                  const GraspReachRequest& request) const {
    const std::size_t threads = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), places.size());
    if (threads <= 1) return reachableGrasps(*p_.world, *p_.object, grasps, places, request);
    std::vector<std::vector<ReachableGrasp>> parts(threads);
    std::vector<std::thread> workers;
    for (std::size_t t = 0; t < threads; ++t) {
      workers.emplace_back([&, t] {
        std::vector<Placement> mine;
        for (std::size_t i = t; i < places.size(); i += threads) mine.push_back(places[i]);
        parts[t] = reachableGrasps(*p_.world, *p_.object, grasps, mine, request);
      });
    }
    for (auto& w : workers) w.join();
    // Back in place order, as one thread would have listed them (deterministic whatever the timing).
    std::vector<ReachableGrasp> all;
    for (const Placement& pl : places)
      for (const auto& part : parts)
        for (const ReachableGrasp& r : part)
          if (r.placement == pl.id) all.push_back(r);
    return all;
  }

  // The configuration with the object lifted straight up by o_.lift, nearest the grasp one.
  bool lifted(Hold& h, geometry::CollisionData& data) {
    const geometry::ArmIkSolver solver(robot_, robot_.arms()[static_cast<std::size_t>(h.arm)].name);
    Pose T = places_[h.place].placement.T_world_object * h.T_object_tcp;
    T.translation().z() += o_.lift;
    const auto solutions = solver.solve(T, {h.q_grasp}).solutions;
    const auto nearest = std::min_element(solutions.begin(), solutions.end(), [&](const Config& a, const Config& b) {
      return (a - h.q_grasp).squaredNorm() < (b - h.q_grasp).squaredNorm();
    });
    if (nearest == solutions.end()) return false;
    Config q = *nearest;
    setHand(h.arm, handOf(h.q_grasp, h.arm), q);
    ++checks_;
    if (checkCollision(*p_.world, data, q, {held(h, true)}).collision) return false;
    h.q_lift = q;
    return true;
  }

  int armIndex(const std::string& name) const {
    for (std::size_t i = 0; i < robot_.arms().size(); ++i)
      if (robot_.arms()[i].name == name) return static_cast<int>(i);
    return 0;
  }
  double handOf(const Config& q, int arm) const {
    const auto& v = robot_.groups()[*robot_.arms()[static_cast<std::size_t>(arm)].hand].variables;
    return v.empty() ? 0.0 : q[v.front()];
  }
  void setHand(int arm, double value, Config& q) const {
    for (int v : robot_.groups()[*robot_.arms()[static_cast<std::size_t>(arm)].hand].variables) q[v] = value;
  }
  // The configuration with `arm`'s joints (and hand) from `source`, the rest from `base`.
  Config withArm(const Config& base, const Config& source, int arm) const {
    Config q = base;
    for (int v : arm_variables_[static_cast<std::size_t>(arm)]) q[v] = source[v];
    setHand(arm, handOf(source, arm), q);
    return q;
  }

  geometry::MovableObject held(const Hold& h, bool check_environment, int second = -1) const {
    geometry::MovableObject m = heldObject(*p_.object, geometry_, hands_[static_cast<std::size_t>(h.arm)], h.T_object_tcp);
    m.check_environment = check_environment;
    if (second >= 0) {
      const auto& other = hands_[static_cast<std::size_t>(holds_[static_cast<std::size_t>(second)].arm)].links;
      m.touching_links.insert(m.touching_links.end(), other.begin(), other.end());
    }
    return m;
  }
  geometry::MovableObject resting(int place) const {
    return {p_.object->name, geometry_, std::nullopt, places_[static_cast<std::size_t>(place)].placement.T_world_object, {}, false};
  }

  int componentOf(const Hold& h) const {
    const PlaceKind k = places_[static_cast<std::size_t>(h.place)].kind;
    if (k == PlaceKind::kAir) return 9;
    return static_cast<int>(k) * 3 + (robot_.arms()[static_cast<std::size_t>(h.arm)].name == "right" ? 0 : 1);
  }

  // --- states and edges ------------------------------------------------------------------
  // State 0: the robot at home, the object at its initial place. State 1: done. State 2 + i:
  // hold i (the object in that hand, at that place; in the air, the other arm at home).
  std::size_t stateCount() const { return 2 + holds_.size(); }
  static int stateOf(std::size_t hold) { return static_cast<int>(2 + hold); }

  void addEdge(int from, int to, EdgeKind kind, std::vector<Leg> legs, int regrasps) {
    Edge e{from, to, kind, std::move(legs), {regrasps, 0.0}, Edge::Status::kUnknown, {}};
    for (const Leg& l : e.legs) e.estimate.seconds += estimateSeconds(l.from, l.to);
    for (const Leg& l : e.legs)
      if (l.kind == StepKind::kGrasp || l.kind == StepKind::kRelease || l.kind == StepKind::kHandover) e.estimate.seconds += kHandAction;
    out_[from].push_back(static_cast<int>(edges_.size()));
    edges_.push_back(std::move(e));
  }

  // Taking the object at hold h from configuration q (the object resting at h's place).
  std::vector<Leg> pick(const Config& q, int h) const {
    const Hold& hold = holds_[static_cast<std::size_t>(h)];
    // Named after the arm that moves, or "both" when the other one goes home on the way.
    const int mover = withArm(q, hold.q_pre, hold.arm).isApprox(hold.q_pre) ? hold.arm : -1;
    return {{StepKind::kTransit, mover, q, hold.q_pre, Leg::Object::kResting, -1, -1, hold.place, false},
            {StepKind::kApproach, hold.arm, hold.q_pre, hold.q_open, Leg::Object::kResting, -1, -1, hold.place, true},
            {StepKind::kGrasp, hold.arm, hold.q_open, hold.q_grasp, Leg::Object::kHeldLoose, h, -1, hold.place, true}};
  }
  // Leaving it resting at hold h's place: the hand opens and backs off.
  std::vector<Leg> release(int h) const {
    const Hold& hold = holds_[static_cast<std::size_t>(h)];
    return {{StepKind::kRelease, hold.arm, hold.q_grasp, hold.q_open, Leg::Object::kHeldLoose, h, -1, hold.place, true},
            {StepKind::kRetreat, hold.arm, hold.q_open, hold.q_pre, Leg::Object::kResting, -1, -1, hold.place, true}};
  }
  // Carrying it from hold a to hold b with the same grasp (lifted off, carried, lowered).
  std::vector<Leg> carry(int a, int b) const {
    const Hold& ha = holds_[static_cast<std::size_t>(a)];
    const Hold& hb = holds_[static_cast<std::size_t>(b)];
    std::vector<Leg> legs;
    if (places_[ha.place].kind != PlaceKind::kAir)
      legs.push_back({StepKind::kTransfer, ha.arm, ha.q_grasp, ha.q_lift, Leg::Object::kHeldLoose, a, -1, ha.place, true});
    legs.push_back({StepKind::kTransfer, ha.arm, ha.q_lift, withArm(ha.q_lift, hb.q_lift, ha.arm), Leg::Object::kHeld, a, -1, ha.place, false});
    if (places_[hb.place].kind != PlaceKind::kAir)
      legs.push_back({StepKind::kTransfer, ha.arm, hb.q_lift, hb.q_grasp, Leg::Object::kHeldLoose, b, -1, hb.place, true});
    return legs;
  }

  void buildEdges() {
    out_.assign(stateCount(), {});
    for (std::size_t i = 0; i < holds_.size(); ++i) {
      const Hold& a = holds_[i];
      const PlaceKind ka = places_[a.place].kind;
      if (ka == PlaceKind::kInitial) addEdge(0, stateOf(i), EdgeKind::kPick, pick(p_.home, static_cast<int>(i)), 0);
      if (ka == PlaceKind::kTarget) {
        std::vector<Leg> legs = release(static_cast<int>(i));
        legs.push_back({StepKind::kTransit, a.arm, a.q_pre, p_.home, Leg::Object::kResting, -1, -1, a.place, false});
        addEdge(stateOf(i), 1, EdgeKind::kPlace, legs, 0);
      }
      for (std::size_t j = 0; j < holds_.size(); ++j) {
        if (i == j) continue;
        const Hold& b = holds_[j];
        const PlaceKind kb = places_[b.place].kind;
        const bool same_grasp = a.grasp == b.grasp && a.flipped == b.flipped && a.arm == b.arm;
        if (same_grasp && a.place != b.place && ka != PlaceKind::kTarget && kb != PlaceKind::kInitial) {
          // Transfer: the same grasp carried to another place (air to air is no use).
          if (ka == PlaceKind::kAir && kb == PlaceKind::kAir) continue;
          const EdgeKind kind = kb == PlaceKind::kAir ? EdgeKind::kToAir : ka == PlaceKind::kAir ? EdgeKind::kFromAir : EdgeKind::kTransfer;
          addEdge(stateOf(i), stateOf(j), kind, carry(static_cast<int>(i), static_cast<int>(j)), 0);
        } else if (!same_grasp && a.place == b.place && ka != PlaceKind::kTarget && ka != PlaceKind::kAir) {
          // Re-grasp where it rests: put down, the hand(s) move, taken again.
          std::vector<Leg> legs = release(static_cast<int>(i));
          for (Leg& l : pick(a.q_pre, static_cast<int>(j))) legs.push_back(l);
          addEdge(stateOf(i), stateOf(j), EdgeKind::kRegrasp, legs, 1);
        } else if (ka == PlaceKind::kAir && a.place == b.place && a.arm != b.arm) {
          addHandover(static_cast<int>(i), static_cast<int>(j));
        }
      }
    }
  }

  // In the air: the free arm comes to hold b while hold a's arm keeps the object, then a lets go
  // and goes home. Only where both hands can hold it at once without collision.
  void addHandover(int a, int b) {
    const Hold& ha = holds_[static_cast<std::size_t>(a)];
    const Hold& hb = holds_[static_cast<std::size_t>(b)];
    const Config both = withArm(ha.q_grasp, hb.q_grasp, hb.arm);
    ++checks_;
    if (checkCollision(*p_.world, handover_data_, both, {held(ha, true, b)}).collision) return;
    const Config b_pre = withArm(ha.q_grasp, hb.q_pre, hb.arm), b_open = withArm(ha.q_grasp, hb.q_open, hb.arm);
    const Config a_open = withArm(both, ha.q_open, ha.arm), a_pre = withArm(both, ha.q_pre, ha.arm);
    const Config b_alone = withArm(p_.home, hb.q_grasp, hb.arm);
    std::vector<Leg> legs{
        {StepKind::kTransit, hb.arm, ha.q_grasp, b_pre, Leg::Object::kHeld, a, -1, ha.place, false},
        {StepKind::kApproach, hb.arm, b_pre, b_open, Leg::Object::kHeld, a, b, ha.place, true},
        {StepKind::kHandover, -1, b_open, both, Leg::Object::kHeld, a, b, ha.place, true},
        {StepKind::kRelease, ha.arm, both, a_open, Leg::Object::kHeld, b, a, ha.place, true},
        {StepKind::kRetreat, ha.arm, a_open, a_pre, Leg::Object::kHeld, b, a, ha.place, true},
        {StepKind::kTransit, ha.arm, a_pre, b_alone, Leg::Object::kHeld, b, -1, ha.place, false}};
    addEdge(stateOf(static_cast<std::size_t>(a)), stateOf(static_cast<std::size_t>(b)), EdgeKind::kHandover, legs, 1);
  }

  // --- planning the edges ----------------------------------------------------------------
  // The arms a leg has to move: those whose joints differ between its ends. The other arm keeps
  // still, as an operator expects of a one-handed carry (planned over both arms, the sampling
  // planner swung the idle arm about: measured, a 30 cm carry of task 1 took 24.8 s).
  std::vector<int> movingVariables(const Leg& l) const {
    std::vector<int> variables;
    for (const auto& vars : arm_variables_) {
      bool moves = false;
      for (int v : vars) moves |= std::abs(l.from[v] - l.to[v]) > 1e-9;
      if (moves) variables.insert(variables.end(), vars.begin(), vars.end());
    }
    if (variables.empty()) {  // nothing to move: the leg's own arm, for the planner's checks
      const auto& vars = arm_variables_[static_cast<std::size_t>(std::max(l.arm, 0))];
      variables.assign(vars.begin(), vars.end());
    }
    return variables;
  }

  bool plan(Edge& e, ManipulationStats& stats) {
    if (e.status != Edge::Status::kUnknown) return e.status == Edge::Status::kValid;
    const auto t = Clock::now();
    ++stats.edges_planned;
    for (const Leg& l : e.legs) {
      MotionRequest request;
      request.resolution = o_.resolution;
      request.time_limit = std::min(o_.edge_time_limit, std::max(0.05, o_.time_limit - since(start_)));
      request.seed = o_.seed;
      request.variables = movingVariables(l);
      if (l.object == Leg::Object::kResting) request.objects.push_back(resting(l.place));
      else request.objects.push_back(held(holds_[static_cast<std::size_t>(l.holder)], l.object == Leg::Object::kHeld, l.second));
      std::vector<Config> path;
      if (l.kind == StepKind::kGrasp || l.kind == StepKind::kRelease || l.kind == StepKind::kHandover) {
        path = {l.from, l.to};  // only a hand moves, onto or off the object
      } else if (l.straight) {
        int checks = 0;
        const bool free = straightLineFree(*p_.world, data_, l.from, l.to, request, checks);
        checks_ += checks;
        if (free) path = {l.from, l.to};
      } else {
        const MotionResult m = motion_.plan(l.from, l.to, request);
        checks_ += m.collision_checks;
        if (m.found()) path = m.path;
      }
      if (path.empty()) {
        e.status = Edge::Status::kInvalid;
        e.paths.clear();
        ++stats.edges_failed;
        stats.seconds_edges += since(t);
        return false;
      }
      e.paths.push_back(std::move(path));
    }
    e.status = Edge::Status::kValid;
    e.estimate.seconds = 0;
    for (std::size_t k = 0; k < e.legs.size(); ++k)
      for (std::size_t s = 1; s < e.paths[k].size(); ++s) e.estimate.seconds += estimateSeconds(e.paths[k][s - 1], e.paths[k][s]);
    stats.seconds_edges += since(t);
    return true;
  }

  // Dijkstra on estimated costs; the path's edges are planned in order, a failed one dropped and
  // the search run again. The result is the fewest re-grasps over the graph's plannable edges.
  std::optional<std::vector<int>> lazyShortestPath(ManipulationStats& stats) {
    while (!timedOut()) {
      const auto t = Clock::now();
      ++stats.searches;
      std::vector<Cost> best(stateCount(), {1 << 30, 0});
      std::vector<int> via(stateCount(), -1);
      using Item = std::pair<Cost, int>;
      auto worse = [](const Item& x, const Item& y) { return y.first < x.first; };
      std::priority_queue<Item, std::vector<Item>, decltype(worse)> open(worse);
      best[0] = {0, 0.0};
      open.push({best[0], 0});
      while (!open.empty()) {
        const auto [cost, s] = open.top();
        open.pop();
        if (best[static_cast<std::size_t>(s)] < cost || s == 1) continue;
        for (int ei : out_[static_cast<std::size_t>(s)]) {
          const Edge& e = edges_[static_cast<std::size_t>(ei)];
          if (e.status == Edge::Status::kInvalid) continue;
          const Cost next = cost + e.estimate;
          if (next < best[static_cast<std::size_t>(e.to)]) {
            best[static_cast<std::size_t>(e.to)] = next;
            via[static_cast<std::size_t>(e.to)] = ei;
            open.push({next, e.to});
          }
        }
      }
      stats.seconds_search += since(t);
      if (via[1] < 0) return std::nullopt;
      const std::vector<int> path = pathTo(via);
      bool valid = true;
      for (int ei : path) {
        if (!plan(edges_[static_cast<std::size_t>(ei)], stats)) {
          valid = false;
          break;
        }
      }
      if (valid) return path;
    }
    return std::nullopt;
  }

  // The paper's search: depth first from the start, edges in the order the components were
  // connected, each planned when first followed.
  std::optional<std::vector<int>> depthFirst(ManipulationStats& stats) {
    const auto t = Clock::now();
    ++stats.searches;
    std::vector<char> visited(stateCount(), 0);
    std::vector<int> path;
    const std::function<bool(int)> visit = [&](int s) {
      if (s == 1) return true;
      if (timedOut()) return false;
      visited[static_cast<std::size_t>(s)] = 1;
      for (int ei : out_[static_cast<std::size_t>(s)]) {
        Edge& e = edges_[static_cast<std::size_t>(ei)];
        if (visited[static_cast<std::size_t>(e.to)] || !plan(e, stats)) continue;
        path.push_back(ei);
        if (visit(e.to)) return true;
        path.pop_back();
      }
      return false;
    };
    const bool found = visit(0);
    stats.seconds_search += since(t);
    if (!found) return std::nullopt;
    return path;
  }

  // Every edge planned, then a breadth-first search by re-grasps (0-1 BFS): the fewest re-grasps
  // over the whole graph, found without estimates or laziness, to check the lazy search by.
  std::optional<std::vector<int>> exhaustive(ManipulationStats& stats) {
    for (Edge& e : edges_) plan(e, stats);
    const auto t = Clock::now();
    ++stats.searches;
    std::vector<int> best(stateCount(), 1 << 30), via(stateCount(), -1);
    std::deque<int> open{0};
    best[0] = 0;
    while (!open.empty()) {
      const int s = open.front();
      open.pop_front();
      for (int ei : out_[static_cast<std::size_t>(s)]) {
        const Edge& e = edges_[static_cast<std::size_t>(ei)];
        if (e.status != Edge::Status::kValid) continue;
        const int next = best[static_cast<std::size_t>(s)] + e.estimate.regrasps;
        if (next >= best[static_cast<std::size_t>(e.to)]) continue;
        best[static_cast<std::size_t>(e.to)] = next;
        via[static_cast<std::size_t>(e.to)] = ei;
        if (e.estimate.regrasps == 0) open.push_front(e.to);
        else open.push_back(e.to);
      }
    }
    stats.seconds_search += since(t);
    if (via[1] < 0) return std::nullopt;
    return pathTo(via);
  }

  // The edges from the start to "done", from the edge each state was reached by.
  std::vector<int> pathTo(const std::vector<int>& via) const {
    std::vector<int> path;
    for (int s = 1; s != 0; s = edges_[static_cast<std::size_t>(via[static_cast<std::size_t>(s)])].from)
      path.push_back(via[static_cast<std::size_t>(s)]);
    std::reverse(path.begin(), path.end());
    return path;
  }

  // The merge optimiser (Fig. 6): two transfers in a row become one (the object need not be put
  // down between them), and two re-grasps in a row at one place become one; repeated until
  // nothing merges.
  void merge(std::vector<int>& path, ManipulationStats& stats) {
    for (bool merged = true; merged && !timedOut();) {
      merged = false;
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const Edge& a = edges_[static_cast<std::size_t>(path[k])];
        const Edge& b = edges_[static_cast<std::size_t>(path[k + 1])];
        const bool transfers = (a.kind == EdgeKind::kTransfer || a.kind == EdgeKind::kToAir || a.kind == EdgeKind::kFromAir) &&
                               (b.kind == EdgeKind::kTransfer || b.kind == EdgeKind::kToAir || b.kind == EdgeKind::kFromAir);
        const bool regrasps = a.kind == EdgeKind::kRegrasp && b.kind == EdgeKind::kRegrasp;
        if (!transfers && !regrasps) continue;
        for (int ei : out_[static_cast<std::size_t>(a.from)]) {
          Edge& direct = edges_[static_cast<std::size_t>(ei)];
          if (direct.to != b.to || !plan(direct, stats)) continue;
          path[k] = ei;
          path.erase(path.begin() + static_cast<long>(k) + 1);
          merged = true;
          break;
        }
        if (merged) break;
      }
    }
  }

  int regrasps(const std::vector<int>& path) const {
    int n = 0;
    for (int ei : path) n += edges_[static_cast<std::size_t>(ei)].estimate.regrasps;
    return n;
  }

  // --- the plan ------------------------------------------------------------------------------
  void assemble(const std::vector<int>& path, ManipulationResult& result) const {
    std::set<int> arms;
    bool handover = false, place_regrasp = false;
    for (int ei : path) {
      const Edge& e = edges_[static_cast<std::size_t>(ei)];
      handover = handover || e.kind == EdgeKind::kHandover;
      place_regrasp = place_regrasp || e.kind == EdgeKind::kRegrasp;
      for (std::size_t k = 0; k < e.legs.size(); ++k) {
        const Leg& l = e.legs[k];
        PlanStep step;
        step.kind = l.kind;
        step.arm = l.arm < 0 ? "both" : robot_.arms()[static_cast<std::size_t>(l.arm)].name;
        if (l.arm >= 0) arms.insert(l.arm);
        if (l.holder >= 0) step.grasp = p_.grasps[static_cast<std::size_t>(holds_[static_cast<std::size_t>(l.holder)].grasp)].id;
        const Place& place = places_[static_cast<std::size_t>(l.place)];
        if (place.kind != PlaceKind::kAir) step.placement = place.placement.id;
        step.path = e.paths[k];
        result.plan.steps.push_back(std::move(step));
      }
      if (e.kind == EdgeKind::kPlace) {
        const Hold& h = holds_[static_cast<std::size_t>(e.from - 2)];
        result.placed = places_[static_cast<std::size_t>(h.place)].placement;
      }
      if (e.to >= 2) {
        const Hold& h = holds_[static_cast<std::size_t>(e.to - 2)];
        const std::string name = componentName(componentOf(h));
        if (result.path.empty() || result.path.back() != name) result.path.push_back(name);
      }
    }
    if (handover && place_regrasp) result.plan.style = "handover+place-regrasp";
    else if (handover) result.plan.style = "handover";
    else if (place_regrasp) result.plan.style = "place-regrasp";
    else result.plan.style = arms.size() == 1 ? robot_.arms()[static_cast<std::size_t>(*arms.begin())].name : "bimanual";
  }

  // The component graph; `solution` (the plan's edges, empty without one) in red.
  std::string graphviz(const ManipulationResult& r, const std::vector<int>& solution) const {
    std::map<std::pair<int, int>, int> links;
    std::set<std::pair<int, int>> used;
    const auto component = [&](int state) { return state == 0 ? -1 : state == 1 ? -2 : componentOf(holds_[static_cast<std::size_t>(state - 2)]); };
    for (const Edge& e : edges_)
      if (e.status != Edge::Status::kInvalid) ++links[{component(e.from), component(e.to)}];
    for (int ei : solution) used.insert({component(edges_[static_cast<std::size_t>(ei)].from), component(edges_[static_cast<std::size_t>(ei)].to)});
    std::ostringstream s;
    s << "digraph manipulation_graph {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
    s << "  start [label=\"start\", shape=ellipse];\n  done [label=\"done\", shape=ellipse];\n";
    for (int c = 0; c < kComponents; ++c) {
      const int n = r.stats.component_nodes.empty() ? 0 : r.stats.component_nodes[static_cast<std::size_t>(c)];
      s << "  c" << c << " [label=\"" << componentName(c) << "\\n" << n << " nodes\"" << (n ? "" : ", color=gray") << "];\n";
    }
    const auto name = [](int c) { return c == -1 ? std::string("start") : c == -2 ? std::string("done") : "c" + std::to_string(c); };
    for (const auto& [key, count] : links) {
      if (key.first == key.second && !used.count(key)) continue;
      const bool on_path = used.count(key) > 0;
      s << "  " << name(key.first) << " -> " << name(key.second) << " [label=\"" << count << "\""
        << (on_path ? ", color=red, penwidth=3" : ", color=gray60") << "];\n";
    }
    s << "}\n";
    return s.str();
  }

  const ManipulationProblem& p_;
  const ManipulationOptions& o_;
  const geometry::RobotModel& robot_;
  geometry::CollisionGeometry geometry_;
  std::vector<HandModel> hands_;
  std::vector<std::vector<int>> arm_variables_;
  SblMotionPlanner motion_;
  geometry::CollisionData data_{*p_.world};
  geometry::CollisionData handover_data_{*p_.world};
  Clock::time_point start_;
  std::vector<Place> places_;
  std::vector<Hold> holds_;
  std::vector<Edge> edges_;
  std::vector<std::vector<int>> out_;
  int checks_ = 0;
};

}  // namespace

std::string_view toString(PlaceKind kind) {
  switch (kind) {
    case PlaceKind::kInitial: return "initial";
    case PlaceKind::kIntermediate: return "intermediate";
    case PlaceKind::kTarget: return "target";
    case PlaceKind::kAir: return "air";
  }
  return "?";
}

std::string componentName(int c) {
  if (c == 9) return "both hands, in the air";
  static const char* places[] = {"initial", "intermediate", "target"};
  static const char* hands[] = {"right", "left", "both"};
  return std::string(places[c / 3]) + " placement, " + hands[c % 3] + " hand";
}

ManipulationResult planManipulation(const ManipulationProblem& problem, const ManipulationOptions& options) {
  GraphPlanner planner(problem, options);
  return planner.run();
}

}  // namespace cellplan::planning

#pragma once
// The manipulation graph of Harada, Tsuji and Laumond (ICRA 2014) as a value: places, holds and
// the edges between holds. Building it (manipulation_planner.h), planning its edges
// (edge_planner.h) and searching it are done by others; this type only keeps the structure.
//
// A hold is the graph's vertex: the object at a place with zero, one or two hands on it. With one
// hand it lies in a component CG_r ∩ CP or CG_l ∩ CP of the paper's Fig. 10 (at the initial, an
// intermediate or a target placement); with both hands in CG_r ∩ CG_l ∩ CP, or in the air
// (CG_r ∩ CG_l, a hand-over). The two holds with no hand on it are the task's start (the robot at
// home, the object where it is) and its end (the robot at home, the object at a target).
//
// An edge is one manipulation between two holds, made of legs that each become a plan step: a
// pick, a place, a transfer (the same grasp carried to another place), a re-grasp where the object
// rests, a second hand joining the first (at a place or in the air) and a hand letting go; and
// with both hands on it as a pair of grasps (bimanual_grasps.h): both take it at once, carry it
// together on a closed chain (the hands' relative pose fixed), and let go of it at once.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/ids.h"
#include "geometry/pose.h"
#include "planning/placement_planner.h"
#include "planning/plan.h"

namespace cellplan::planning {

using PlaceId = geometry::Id<struct PlaceTag>;
using HoldId = geometry::Id<struct HoldTag>;
using EdgeId = geometry::Id<struct EdgeTag>;

enum class PlaceKind { kInitial, kIntermediate, kTarget, kAir };
std::string_view toString(PlaceKind kind);

struct Place {
  PlaceKind kind = PlaceKind::kIntermediate;
  Placement placement;  // in the air: T_world_object, id -1, no surface
};

// One hand on the object. The configurations are the whole robot's: this arm (and the chest, when
// it turns to reach) set, every other joint at home.
struct HandHold {
  int arm = 0;
  int grasp = 0;  // index into the problem's grasps
  bool flipped = false;
  geometry::Pose T_object_tcp;
  Eigen::VectorXd q_grasp;  // closed on the object
  Eigen::VectorXd q_open;   // opened to the pre-grasp width, still at the grasp
  Eigen::VectorXd q_pre;    // backed off along the approach
  Eigen::VectorXd q_lift;   // the object lifted off its support (at a placement; in the air q_grasp)

  // The same arm and grasp (a transfer keeps this).
  bool sameGrasp(const HandHold& o) const { return arm == o.arm && grasp == o.grasp && flipped == o.flipped; }
};

struct Hold {
  PlaceId place{0};
  std::vector<HandHold> hands;  // none (start, end), one, or two (different arms)
  Eigen::VectorXd q;            // the robot with every hand of `hands` closed on the object
  // Two hands at a placement whose grasps are a pair that carries the object together (index
  // into the problem's grasp pairs): a bimanual hold. None: one hand, or two changing hands.
  std::optional<int> pair;
  bool bimanual() const { return pair.has_value(); }
};

enum class LegObject {
  kResting,    // where it lies, an obstacle to the robot
  kHeld,       // in the holder's hand, checked against the robot and the cell
  kHeldLoose,  // in the hand but still on (or just off) its support: in contact with it (kContactTolerance)
};

// One motion of an edge, a step of the plan.
struct Leg {
  StepKind kind = StepKind::kTransit;
  int arm = -1;  // the arm that moves or acts; -1: both
  Eigen::VectorXd from, to;
  LegObject object = LegObject::kResting;
  int holder = -1;                                           // the arm holding it (kHeld, kHeldLoose)
  geometry::Pose T_object_tcp = geometry::Pose::Identity();  // the holder's grasp
  int touching = -1;                                         // the other arm, whose hand is on it or comes to it
  PlaceId place{0};                                          // where it rests, is taken or put down
  bool straight = false;                                     // must be the straight line (approach, retreat, lift)
  std::optional<int> grasp, other_grasp;                     // for the plan step: the acting hand's grasp, the other's
  // Both hands hold it (holder and touching): the other hand's grasp, whose pose relative to the
  // holder's the motion keeps (a closed chain: the legs of a bimanual carry).
  std::optional<geometry::Pose> T_object_other_tcp;
  bool closedChain() const { return T_object_other_tcp.has_value(); }
};

enum class EdgeKind {
  kPick,
  kPlace,
  kTransfer,
  kRegrasp,
  kJoin,
  kLeave,
  kHandoverIn,
  kHandoverOut,
  kBimanualPick,
  kBimanualCarry,
  kBimanualPlace,  // both hands at once, as a pair of grasps
};
// Edges that hold the object up with one hand alone (a transfer, the carries of a hand-over).
bool carriesWithOneHand(EdgeKind kind);
bool isBimanual(EdgeKind kind);
std::string_view toString(EdgeKind kind);

enum class EdgeStatus { kUnknown, kValid, kInvalid };

struct Edge {
  HoldId from{0}, to{0};
  EdgeKind kind = EdgeKind::kTransfer;
  std::vector<Leg> legs;
  int regrasps = 0;      // 1 where a hand takes a new grasp on the object (re-grasp, a second hand)
  double seconds = 0.0;  // motion time: estimated, then from the planned paths
  EdgeStatus status = EdgeStatus::kUnknown;
  std::vector<std::vector<Eigen::VectorXd>> paths;  // one per leg, once planned
};

// The ten components: {initial, intermediate, target} x {right, left, both} and the air (both).
inline constexpr int kComponents = 10;
std::string componentName(int component);

class ManipulationGraph {
 public:
  explicit ManipulationGraph(std::vector<std::string> arm_names);

  // The start and the end, the first two holds whoever builds the graph adds.
  static constexpr HoldId kStart = HoldId(0), kEnd = HoldId(1);

  PlaceId addPlace(Place place);
  HoldId addHold(Hold hold);
  EdgeId addEdge(Edge edge);

  const Place& place(PlaceId id) const { return places_[id.index()]; }
  const Hold& hold(HoldId id) const { return holds_[id.index()]; }
  const Edge& edge(EdgeId id) const { return edges_[id.index()]; }
  Edge& edge(EdgeId id) { return edges_[id.index()]; }
  const std::vector<EdgeId>& out(HoldId id) const { return out_[id.index()]; }
  std::size_t placeCount() const { return places_.size(); }
  std::size_t holdCount() const { return holds_.size(); }
  std::size_t edgeCount() const { return edges_.size(); }
  const std::vector<std::string>& armNames() const { return arm_names_; }

  // The component (0..kComponents-1) a hold with hands is in; -1 for the start and the end.
  int component(HoldId id) const;
  // Holds per component.
  std::vector<int> componentSizes() const;

 private:
  std::vector<std::string> arm_names_;
  std::vector<Place> places_;
  std::vector<Hold> holds_;
  std::vector<Edge> edges_;
  std::vector<std::vector<EdgeId>> out_;
};

}  // namespace cellplan::planning

#pragma once
// Builds the manipulation graph of a problem: the holds at the initial place, at the target's
// candidate placements (a batch at a time, best first), at sampled intermediate places and in
// sampled hand-over poses, and every edge between them. Which samples are kept follows the
// paper's Visibility-PRM: a place is kept when its grasps join grasps that were not connected
// (by re-grasps anywhere in the graph), or, once the start's grasps reach a target's, when it
// lowers the number of re-grasps the graph needs.

#include <functional>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "geometry/collision_world.h"
#include "graph_search.h"
#include "planning/grasp_reachability.h"
#include "planning/hand_model.h"
#include "planning/manipulation_graph.h"
#include "planning/manipulation_planner.h"

namespace cellplan::planning {

class GraphBuilder {
 public:
  GraphBuilder(const ManipulationProblem& problem, const ManipulationOptions& options, ManipulationGraph& graph,
               ManipulationStats& stats);

  // The start, the end, the initial place and any given intermediate places and hand-over poses.
  void begin();
  // The next batch of target candidates; false when every one has been evaluated.
  bool addTargetBatch();
  bool targetsLeft() const { return next_target_ < problem_.targets.size(); }
  // Draws intermediate places and hand-over poses, a batch at a time, until the graph needs no
  // more (connected, with at most one re-grasp, after `after_connection` more draws), the budgets
  // of options.place_samples and air_samples are spent, or the deadline passes.
  void sample(const Deadline& deadline, int after_connection);
  // Keeps the next `count` drawn places and poses that offer another way out of the start's grasps
  // (after the edges of every path failed to plan).
  void sampleAlternatives(const Deadline& deadline, int count);
  bool samplesLeft() const;

  // The re-grasps the graph needs at least, from the grasps it reaches at each place (motions not
  // yet planned); kUnreachable when no chain of places connects the start's grasps to a target's.
  static constexpr int kUnreachable = 1 << 20;
  int neededRegrasps(const std::vector<int>* extra_hub = nullptr) const;
  bool holdsAt(PlaceKind kind) const;
  bool bimanualAt(PlaceKind kind) const;  // a hold with both hands as a grasp pair there
  // The arms with a hold at places of this kind.
  std::set<int> armsAt(PlaceKind kind) const;
  // The problem's grasps, as the holds index them.
  const std::vector<Grasp>& grasps() const { return problem_.grasps; }

 private:
  struct Sample {
    PlaceKind kind;
    Placement placement;
  };
  int key(const HandHold& h) const;
  std::vector<ReachableGrasp> reach(const std::vector<int>& grasps, const std::vector<Placement>& places) const;
  std::vector<HandHold> handHolds(const Place& place, const std::vector<ReachableGrasp>& reach);
  bool lifted(const Place& place, HandHold& h);
  using HandPairs = std::vector<std::pair<HandHold, HandHold>>;
  // Both hands on it at once (the chest alike, the arms, hands and object clear of each other).
  bool bothFree(const Place& place, const HandHold& a, const HandHold& b);
  HandPairs pairs(const Place& place, const std::vector<HandHold>& hands);
  // The problem's grasp pairs that both arms take here (a on the first arm, b on the second).
  HandPairs carryPairs(const Place& place, const std::vector<HandHold>& hands);
  std::optional<int> pairOf(const HandHold& a, const HandHold& b) const;
  std::set<int> pairGrasps(const std::vector<const std::vector<ReachableGrasp>*>& reaches) const;
  // The key of two hands carrying it together: the pair, which arm has which grasp, the fingers.
  int carryKey(const HandHold& a, const HandHold& b) const;
  std::vector<int> keysOf(const Place& place, const std::vector<HandHold>& hands, const HandPairs& both,
                          const HandPairs& carry) const;

  PlaceId addPlace(const Place& place, const std::vector<HandHold>& hands, const HandPairs& both,
                   const HandPairs& carry);
  HoldId addOneHand(PlaceId place, const HandHold& hand);
  HoldId addBothAtPlacement(PlaceId place, const HandHold& a, const HandHold& b, HoldId ha, HoldId hb,
                            std::optional<int> pair);
  // A bimanual hold's own edges: taken and let go with both hands at once, carried together.
  void addCarryEdges(HoldId hold);
  void carriesWith(HoldId id, std::vector<HoldId>& same, const std::function<void(HoldId, HoldId)>& carry);
  void addBothInAir(PlaceId place, const HandHold& a, const HandHold& b);
  void addEdge(HoldId from, HoldId to, EdgeKind kind, std::vector<Leg> legs, int regrasps);
  void addHandoverIn(HoldId from, HoldId air, int giving);
  void addHandoverOut(HoldId air, HoldId to, int keeping);

  // Legs.
  std::vector<Leg> pickLegs(const Eigen::VectorXd& from, const Hold& hold, PlaceId place) const;
  std::vector<Leg> releaseLegs(const Hold& hold, PlaceId place) const;
  Eigen::VectorXd withArm(const Eigen::VectorXd& base, const Eigen::VectorXd& source, int arm) const;
  Leg held(StepKind kind, int arm, const Eigen::VectorXd& from, const Eigen::VectorXd& to, LegObject object,
           const HandHold& holder, int touching, PlaceId place, bool straight) const;
  // Held by both hands of a bimanual hold: the closed chain of its two grasps.
  Leg heldByBoth(StepKind kind, const Eigen::VectorXd& from, const Eigen::VectorXd& to, LegObject object,
                 const Hold& hold, PlaceId place, bool straight) const;
  std::vector<Leg> bimanualPickLegs(const Hold& hold) const;
  std::vector<Leg> bimanualPlaceLegs(const Hold& hold) const;
  Eigen::VectorXd lifted(const Hold& hold) const;  // both arms with the object lifted

  // Which of the evaluated samples join the graph: every one (given places), those that connect or
  // lower the re-grasps needed, or those that offer the start's grasps another way.
  enum class Keep { kAll, kConnecting, kAlternatives };
  int evaluate(const std::vector<Sample>& samples, Keep keep);
  std::vector<Sample> draw(int places, int airs);
  int find(int key) const;

  const ManipulationProblem& problem_;
  const ManipulationOptions& options_;
  ManipulationGraph& graph_;
  ManipulationStats& stats_;
  const geometry::RobotModel& robot_;
  geometry::CollisionGeometry geometry_, hull_;
  std::vector<HandModel> hands_;
  std::vector<std::vector<int>> arm_variables_;
  geometry::CollisionData data_;
  std::mt19937_64 rng_;

  std::vector<Grasp> grasps_;                  // the problem's, with id = index
  std::set<int> chosen_;                       // the grasps the graph uses
  std::vector<ReachableGrasp> initial_reach_;  // every grasp at the initial place
  PlaceId initial_{0};
  std::size_t next_target_ = 0;

  std::map<PlaceId, std::vector<HoldId>> one_hand_;                // per place
  std::map<int, std::vector<HoldId>> by_key_;                      // one-hand holds at placements, per grasp key
  std::map<int, std::vector<std::pair<HoldId, int>>> air_by_key_;  // air holds and the hand with the key
  std::map<int, std::vector<HoldId>> carry_by_key_;                // bimanual holds, per carry key
  std::map<std::pair<int, int>, int> pair_index_;                  // the grasp pair of two grasps (lower first)
  std::set<int> initial_keys_, target_keys_;
  std::vector<std::vector<int>> hubs_;  // grasp keys of each place where a re-grasp can happen
  mutable std::map<int, int> parent_;   // union-find over grasp keys joined at hubs
};

}  // namespace cellplan::planning

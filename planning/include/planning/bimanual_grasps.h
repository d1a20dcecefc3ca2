#pragma once
// Grasps for two hands: pairs of one-hand grasps (grasp_planner.h) on one object that two arms
// take at once to carry it together, and the rule that says when an object needs both hands.
//
// A pair is two grasps on opposite sides (or ends) of the centre of mass, so that the weight is
// shared: the lever rule along the line between the grasp centres gives each hand its part. The
// hands must be apart (their open hands, at the grasp and backed off along the approach, clear of
// each other) and within what both arms reach together. Pairs are scored for how far apart the
// hands hold it (the lever against its turning in them), how evenly they share the weight, how
// little torque the line between them leaves, and the grasps' own scores.

#include <optional>
#include <string>
#include <vector>

#include "geometry/robot_model.h"
#include "planning/grasp_planner.h"
#include "planning/hand_model.h"
#include "planning/object_model.h"

namespace cellplan::planning {

struct GraspPair {
  int id = 0;
  int first = 0, second = 0;  // indices into the one-hand grasps; either arm may take either
  double distance = 0.0;      // m between the two grasp centres
  double share_first = 0.5;   // part of the weight on the hand at `first` (the rest on the other)
  double score = 0.0;         // 0..1, higher is better
};

struct GraspPairRequest {
  double max_distance = 1.0;  // m between the grasp centres: what both arms reach together
  double clearance = 0.01;    // m the open fingers keep from the object (the grasp planner's)
  // The object's weight and what one arm carries: a pair that puts more on one hand is dropped
  // (no payload: not checked).
  double mass = 0.0;
  std::optional<double> arm_payload;
  std::size_t max_pairs = 200;  // best-scored kept
  int pairs_per_grasp = 2;      // pairs a grasp may be in
};

// The pairs for a problem whose one-hand grasps are `grasps` (planGrasps with `one_hand`): the
// pairs are drawn from a pool four times as large (one hand's best grasps lie near the centre of
// mass, a pair's far from it), and the pairs' grasps not among `grasps` are appended to it, the
// pairs' indices into it.
std::vector<GraspPair> addGraspPairs(const ObjectModel& object, const HandModel& hand, const GraspRequest& one_hand,
                                     const GraspPairRequest& request, std::vector<Grasp>& grasps);

// What both arms reach together: the shoulders' distance and each arm's length, from the model.
double bothArmsReach(const geometry::RobotModel& robot);

// The request for this robot and object: both arms' reach, the object's mass, one arm's payload.
GraspPairRequest graspPairRequest(const geometry::RobotModel& robot, const ObjectModel& object);

std::vector<GraspPair> planGraspPairs(const ObjectModel& object, const HandModel& hand,
                                      const std::vector<Grasp>& grasps, const GraspPairRequest& request);

// How many hands may carry the object: a task's own choice ("one", "both", "any"), or both when
// its mass is over one arm's payload (none when it is over both arms'). An object no one hand
// grasps (every grasp too wide for the stroke) has no one-hand hold and no pair either: the
// hands the grasps give decide there. The reason says which rule decided.
enum class Hands { kAny, kOne, kBoth };
struct HandsRule {
  Hands hands = Hands::kAny;
  std::string reason;      // why (empty for kAny with nothing to say)
  bool too_heavy = false;  // over what both arms carry: no plan
};
// Throws InputError for an unknown choice.
Hands parseHands(const std::string& choice);
HandsRule handsFor(Hands asked, double mass, const std::optional<geometry::RobotDescription::Payload>& payload);

}  // namespace cellplan::planning

#include "planning/bimanual_grasps.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/input_checks.h"
#include "geometry/kinematics.h"

namespace cellplan::planning {
namespace {

// The open hand at a grasp and backed off along its approach to the pre-grasp, as the approach
// legs move it: two hands whose sweeps meet cannot take their grasps together.
bool handsClear(const HandModel& hand, const Grasp& a, const Grasp& b, double clearance) {
  const geometry::CollisionGeometry open_a(hand.shapes(a.width + 2 * clearance));
  const geometry::CollisionGeometry open_b(hand.shapes(b.width + 2 * clearance));
  for (double back : {0.0, 0.5, 1.0}) {
    geometry::Pose Ta = a.T_object_tcp, Tb = b.T_object_tcp;
    Ta.translation() -= back * a.pre_grasp_offset * a.approach();
    Tb.translation() -= back * b.pre_grasp_offset * b.approach();
    if (geometry::collide(open_a, Ta, open_b, Tb)) return false;
  }
  return true;
}

}  // namespace

double bothArmsReach(const geometry::RobotModel& robot) {
  if (robot.arms().size() < 2) return 0.0;
  geometry::KinematicsData kin(robot);
  geometry::forwardKinematics(robot, robot.defaultConfiguration(), kin);
  std::vector<Eigen::Vector3d> shoulders;
  double longest = 0.0;
  for (const auto& arm : robot.arms()) {
    const geometry::Joint& j0 = robot.joint(robot.armGroup(arm).joints.front());
    shoulders.push_back((kin.linkPose(j0.parent) * j0.T_parent_joint).translation());
    // The arm's length: its joints' offsets from the shoulder out to the TCP, stretched in a line.
    double length =
        (kin.linkPose(arm.tcp).translation() - kin.linkPose(robot.joint(arm.chain.back()).child).translation()).norm();
    bool past_shoulder = false;
    for (geometry::JointId j : arm.chain) {
      if (past_shoulder) length += robot.joint(j).T_parent_joint.translation().norm();
      past_shoulder = past_shoulder || j == robot.armGroup(arm).joints.front();
    }
    longest = std::max(longest, length);
  }
  return (shoulders[0] - shoulders[1]).norm() + 2.0 * longest;
}

GraspPairRequest graspPairRequest(const geometry::RobotModel& robot, const ObjectModel& object) {
  GraspPairRequest request;
  request.max_distance = bothArmsReach(robot);
  request.mass = object.mass.mass;
  if (const auto& payload = robot.description().payload) request.arm_payload = payload->arm_kg;
  return request;
}

std::vector<GraspPair> planGraspPairs(const ObjectModel& object, const HandModel& hand,
                                      const std::vector<Grasp>& grasps, const GraspPairRequest& request) {
  const Eigen::Vector3d& com = object.mass.center_of_mass;
  std::vector<GraspPair> candidates;
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    for (std::size_t j = i + 1; j < grasps.size(); ++j) {
      const Eigen::Vector3d a = grasps[i].T_object_tcp.translation(), b = grasps[j].T_object_tcp.translation();
      const Eigen::Vector3d line = b - a;
      const double distance = line.norm();
      if (distance < 1e-6 || distance > request.max_distance) continue;
      // Opposite sides of the centre of mass: it projects between the two grasp centres.
      const double t = (com - a).dot(line) / (distance * distance);
      if (t <= 0.0 || t >= 1.0) continue;
      GraspPair p;
      p.first = static_cast<int>(i);
      p.second = static_cast<int>(j);
      p.distance = distance;
      p.share_first = 1.0 - t;  // the lever rule: the nearer hand bears more
      if (request.arm_payload && request.mass * std::max(p.share_first, 1.0 - p.share_first) > *request.arm_payload)
        continue;
      const double balance = 1.0 - std::abs(2.0 * t - 1.0);
      // The centre of mass off the line between the hands twists the object in them; hands far
      // apart hold it against turning with a longer lever (up to the object's length).
      const double off_line = (com - (a + t * line)).norm() / std::max(1e-6, 0.5 * object.extent.norm());
      const double spread = std::min(1.0, distance / object.extent.maxCoeff());
      p.score = 0.1 * (grasps[i].score + grasps[j].score) + 0.25 * balance + 0.15 * std::max(0.0, 1.0 - off_line) +
                0.4 * spread;
      candidates.push_back(p);
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const GraspPair& x, const GraspPair& y) { return x.score > y.score; });
  std::vector<GraspPair> pairs;
  // A grasp in a few pairs at most, so that the pairs spread over the object: where the robot
  // reaches only part of it, some of them are there.
  std::map<int, int> uses;
  for (const GraspPair& p : candidates) {
    if (pairs.size() >= request.max_pairs) break;
    if (uses[p.first] >= request.pairs_per_grasp || uses[p.second] >= request.pairs_per_grasp) continue;
    if (!handsClear(hand, grasps[static_cast<std::size_t>(p.first)], grasps[static_cast<std::size_t>(p.second)],
                    request.clearance))
      continue;
    ++uses[p.first], ++uses[p.second];
    pairs.push_back(p);
    pairs.back().id = static_cast<int>(pairs.size()) - 1;
  }
  return pairs;
}

std::vector<GraspPair> addGraspPairs(const ObjectModel& object, const HandModel& hand, const GraspRequest& one_hand,
                                     const GraspPairRequest& request, std::vector<Grasp>& grasps) {
  GraspRequest wide = one_hand;
  wide.max_grasps = 4 * one_hand.max_grasps;
  const std::vector<Grasp> pool = planGrasps(object, hand, wide).grasps;
  std::vector<GraspPair> pairs = planGraspPairs(object, hand, pool, request);
  // The pool's first grasps are `grasps` (the same planner, sorted alike, cut later): the rest
  // are appended as the pairs use them.
  const int kept = static_cast<int>(grasps.size());
  std::map<int, int> appended;
  for (GraspPair& pair : pairs) {
    for (int* g : {&pair.first, &pair.second}) {
      if (*g < kept) continue;
      const auto [it, added] = appended.try_emplace(*g, static_cast<int>(grasps.size()));
      if (added) {
        grasps.push_back(pool[static_cast<std::size_t>(*g)]);
        grasps.back().id = it->second;
      }
      *g = it->second;
    }
  }
  return pairs;
}

Hands parseHands(const std::string& choice) {
  if (choice == "any") return Hands::kAny;
  if (choice == "one") return Hands::kOne;
  if (choice == "both") return Hands::kBoth;
  throw geometry::InputError("hands: '" + geometry::printable(choice, 60) + "' is none of one, both, any");
}

HandsRule handsFor(Hands asked, double mass, const std::optional<geometry::RobotDescription::Payload>& payload) {
  HandsRule rule{asked, {}, false};
  std::ostringstream why;
  if (payload && mass > payload->both_kg) {
    why << "the object's " << mass << " kg is over what both arms carry (" << payload->both_kg << " kg)";
    return {Hands::kBoth, why.str(), true};
  }
  if (payload && mass > payload->arm_kg) {
    why << "the object's " << mass << " kg is over one arm's payload of " << payload->arm_kg << " kg";
    if (asked == Hands::kOne) return {Hands::kOne, why.str() + ", and the task asks for one hand", true};
    return {Hands::kBoth, why.str() + ": both hands carry it", false};
  }
  if (asked == Hands::kBoth) rule.reason = "the task asks for both hands";
  if (asked == Hands::kOne) rule.reason = "the task asks for one hand";
  return rule;
}

}  // namespace cellplan::planning

#pragma once
// Which (grasp, placement, arm) the robot can take: the arm configurations reaching the grasp
// at the placement, collision-free with the object in the hand, and the pre-grasp configuration
// back along the approach, free with the object still resting. What the manipulation graph
// starts from.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "planning/grasp_planner.h"
#include "planning/placement_planner.h"

namespace cellplan::planning {

struct ReachableGrasp {
  int grasp = 0;
  bool flipped = false;  // with the fingers swapped (Grasp::flippedTcp)
  int placement = 0;
  std::string arm;
  Eigen::VectorXd q_grasp;      // hand closed to the grasp width
  Eigen::VectorXd q_pre_grasp;  // hand open, pre_grasp_offset back along the approach
};

struct GraspReachRequest {
  std::vector<std::string> arms;  // empty: every arm
  Eigen::VectorXd seed;           // where the other joints are (e.g. the initial pose); empty: initial or neutral
  double clearance = 0.01;        // m the open fingers keep from the object on each side
  // Where an arm reaches no grasp at a placement with the seed's chest angle, try again with the
  // chest turned toward the object (HiroNX's way to reach across the table).
  bool turn_chest = false;
};

// The object held by an arm's hand at a grasp: attached to the TCP, its fingers and palm allowed to touch.
geometry::MovableObject heldObject(const ObjectModel& object, const geometry::CollisionGeometry& geometry,
                                   const HandModel& hand, const geometry::Pose& T_object_tcp);

std::vector<ReachableGrasp> reachableGrasps(const geometry::CollisionWorld& world, const ObjectModel& object,
                                            const std::vector<Grasp>& grasps, const std::vector<Placement>& placements,
                                            const GraspReachRequest& request = {});

}  // namespace cellplan::planning

#pragma once
// The object as the motion of one leg of the manipulation graph sees it, for the collision
// checks of every edge planner: resting where it lies (an obstacle to every link), or in the
// holder's hand (moving with it, the holder's hand and a second hand on it allowed to touch it),
// checked against the cell with a clearance while it is carried.

#include <vector>

#include "geometry/collision_world.h"
#include "planning/hand_model.h"
#include "planning/manipulation_graph.h"
#include "planning/object_model.h"

namespace cellplan::planning {

class LegObjects {
 public:
  LegObjects(const geometry::CollisionWorld& world, const ObjectModel& object);
  std::vector<geometry::MovableObject> of(const ManipulationGraph& graph, const Leg& leg) const;
  const HandModel& hand(int arm) const { return hands_[static_cast<std::size_t>(arm)]; }

 private:
  const ObjectModel& object_;
  geometry::CollisionGeometry geometry_;
  // The object grown by kCarryClearance on every side, checked against the cell alone while it
  // is carried: a discrete check misses a graze between two checks up to half the distance a
  // point moves in one step (0.005 rad at 0.6 m: 1.5 mm); the margin covers it.
  geometry::CollisionGeometry clearance_geometry_;
  std::vector<geometry::LinkId> robot_links_;
  std::vector<HandModel> hands_;
};

}  // namespace cellplan::planning

#pragma once
// The object as the motion of one leg of the manipulation graph sees it, for the collision
// checks of every edge planner: resting where it lies (an obstacle to every link), or in the
// holder's hand (moving with it, the holder's hand and a second hand on it allowed to touch it),
// checked against the cell with a clearance while it is carried, and in contact with its support
// (geometry::kContactTolerance) while it is lifted off or lowered onto it.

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
  // is carried: a margin the executed motion keeps, whose chords cut the corners of the planned
  // path's (execution/motion_check.h).
  geometry::CollisionGeometry clearance_geometry_;
  std::vector<geometry::LinkId> robot_links_;
  std::vector<HandModel> hands_;
};

}  // namespace cellplan::planning

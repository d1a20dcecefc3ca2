#pragma once
// Where an object let go of comes to rest, or whether it falls: resting on a support surface of
// the scene means its lowest point lies on the surface's plane within a contact tolerance, the
// points within that tolerance of the plane (its contact face) lie on the surface's polygon, and
// they surround the projection of its centre of mass (a stable pose, not a tilt onto an edge).
// What the motion check asks of every release, and hironx-sim of every hand that opens.

#include <string>
#include <vector>

#include "geometry/pose.h"
#include "geometry/scene.h"
#include "planning/object_model.h"

namespace cellplan::planning {

struct SupportVerdict {
  bool supported = false;
  std::string surface;  // the surface it rests on; or the nearest below it
  std::string why;      // when not supported: where it is and why it would fall
  double height = 0.0;  // its lowest point over that surface's plane, m (within the tolerance when supported)
};

SupportVerdict supportAt(const ObjectModel& object, const geometry::Pose& T_world_object,
                         const std::vector<geometry::SupportSurface>& surfaces, double tolerance);

}  // namespace cellplan::planning

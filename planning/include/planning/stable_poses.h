#pragma once
// The ways an object can rest on a flat support: faces of its convex hull onto which the centre
// of mass projects inside, with a margin, and how far it tilts before it tips over.

#include <Eigen/Core>
#include <vector>

#include "geometry/polygon2d.h"
#include "geometry/pose.h"
#include "planning/object_model.h"

namespace cellplan::planning {

struct StablePose {
  int id = 0;
  Eigen::Vector3d face_normal;  // object frame, pointing down onto the support
  double margin = 0.0;          // m from the centre of mass's projection to the face's nearest edge
  double tip_angle = 0.0;       // rad of tilt about that edge before the object tips over
  bool less_stable = false;     // tips over at less than StablePoseRequest::less_stable_below
  // The object resting on a support frame at yaw 0: the face on z = 0, the centre of mass above
  // the origin.
  geometry::Pose T_support_object;
  geometry::Polygon2d footprint;  // the object's outline on the support (convex), support frame
};

struct StablePoseRequest {
  double min_margin = 0.003;         // m
  double min_tip_angle = 0.175;      // rad (10 deg): a tessellated cylinder's side rolls
  double less_stable_below = 0.524;  // rad (30 deg)
};

// Most stable first.
std::vector<StablePose> stablePoses(const ObjectModel& object, const StablePoseRequest& request = {});

}  // namespace cellplan::planning

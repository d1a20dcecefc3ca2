#pragma once
// One arm's two-finger parallel hand as the grasp planner sees it: its shapes in the TCP frame at
// a given opening, the stroke, and the finger pads. Read from the robot model, not built in.

#include <vector>

#include "geometry/robot_model.h"
#include "geometry/shape.h"

namespace cellplan::planning {

struct HandModel {
  double max_opening = 0.0;  // m between the finger pads
  // Finger pad rectangle, in the TCP frame: along the approach (z) and across it (x).
  double pad_z_min = 0.0, pad_z_max = 0.0;
  double pad_x_min = 0.0, pad_x_max = 0.0;
  std::vector<geometry::LinkId> links;  // the hand's links (palm and fingers): they touch a held object
  // Collision shapes of the hand in the TCP frame with the fingers `opening` apart.
  std::vector<geometry::PlacedShape> shapes(double opening) const;

  const geometry::RobotModel* robot = nullptr;
  const geometry::Arm* arm = nullptr;
};

// Throws InputError when the arm has no hand group.
HandModel handModel(const geometry::RobotModel& robot, const geometry::Arm& arm);

}  // namespace cellplan::planning

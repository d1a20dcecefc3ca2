#pragma once
// The object a cell job moves, in the perceived cell: taken out of the cell's obstacles where it
// stands, chosen among the perceived objects (the one the robot can best grasp), and, for a
// demonstration, a free spot to start from and one to put it down at.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/grasp_planner.h"
#include "planning/grasp_reachability.h"
#include "planning/object_model.h"
#include "planning/placement_planner.h"

namespace cellplan::cell {

// The perceived cell sees the object to be moved as an obstacle (and its top as a surface): what
// lies mostly (half its box or more) within the box of the object's hull at `pose`, grown by 2 cm
// for the reconstruction's margins and noise, is the object and is dropped. The unknown space
// loses that box too: the object is known to fill its inside, and the part of its own shadow
// within 2 cm of it is the reconstruction's margin; beyond, the shadow stays. Returns how many
// obstacles and surfaces were dropped.
int dropTheObject(geometry::Scene& scene, const planning::ObjectModel& object, const geometry::Pose& pose);

// A perceived object as the planner's object: its mesh (in its frame), with the mass given.
planning::ObjectModel objectModelOf(const geometry::PerceivedObject& object, const planning::ObjectOptions& options);

struct ChosenObject {
  const geometry::PerceivedObject* object = nullptr;
  int reachable = 0;  // (grasp, arm) pairs the robot reaches where it stands
};

// `choice`: "auto", the perceived object with the most grasps the robot's arms reach where it
// stands (ties: the nearer to WAIST); else a perceived object's id. Throws InputError for an id
// the scene does not have, TaskNotPossible (cell_stages.h) when no perceived object can be grasped
// where it stands, with each one's reason.
ChosenObject chooseObject(const geometry::Scene& scene, const std::shared_ptr<const geometry::RobotModel>& robot,
                          const std::string& choice, const planning::ObjectOptions& options);

// Free spots of the scene's largest surface for an object, for a demonstration: where it starts
// and where it goes. Each spot's grasps are looked at only when it is asked for, nearest first.
class SpotChooser {
 public:
  static constexpr double kTargetDistance = 0.15;  // m a target is from the start at least: a move worth seeing

  // Throws TaskNotPossible when the scene has no support surface.
  SpotChooser(const geometry::Scene& scene, std::shared_ptr<const geometry::RobotModel> robot,
              const planning::ObjectModel& object);
  // Where a demonstration starts: a spot the right hand reaches. Throws TaskNotPossible when none.
  geometry::Pose start() const;
  // Where it goes: the nearest spot a hand reaches kTargetDistance or more from `from`. Throws
  // TaskNotPossible when none.
  geometry::Pose target(const geometry::Pose& from) const;

 private:
  bool reached(const planning::Placement& spot, const std::string& arm) const;  // arm empty: either
  std::shared_ptr<const geometry::RobotModel> robot_;
  const planning::ObjectModel& object_;
  geometry::CollisionWorld world_;
  std::vector<planning::Placement> spots_;
  std::vector<planning::Grasp> grasps_;
  planning::GraspReachRequest reach_;
};

}  // namespace cellplan::cell

#pragma once
// A task (task.json) to a manipulation plan: the cell, the robot, the object and its grasps, the
// target's candidate placements, the intermediate places for re-grasping and the air poses for
// hand-overs, handed to the manipulation graph.
#include <memory>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/manipulation_graph.h"
#include "planning/plan.h"
#include "planning/task.h"

namespace cellplan::planning {

struct TaskSetup {
  Task task;
  std::shared_ptr<const geometry::RobotModel> robot;
  geometry::Scene scene;
  std::unique_ptr<geometry::CollisionWorld> world;
  ObjectModel object;
  ManipulationProblem problem;
  std::string no_target_reason;  // set when the target has no placement at all
  double seconds = 0.0;          // loading, grasps, placements
};

struct TaskSetupOptions {
  std::size_t max_targets = 8;        // candidate target placements kept (spread over the yaws)
  std::size_t max_intermediates = 6;  // places both arms reach, for putting down and re-grasping
  double intermediate_spacing = 0.1;  // m between intermediate candidates on the surfaces
  double air_height = 0.2;            // m above the largest surface where hand-overs happen
};

// What a plan made from this set-up carries of its cell: the scene file and the object.
void describeCell(const TaskSetup& setup, Plan& plan);

// Throws InputError for a bad task, scene, robot or object file.
TaskSetup setUpTask(const Task& task, const TaskSetupOptions& options = {});
// The same in a given scene (a perceived one) instead of the task's scene file.
TaskSetup setUpTask(const Task& task, geometry::Scene scene, const TaskSetupOptions& options = {});

}  // namespace cellplan::planning

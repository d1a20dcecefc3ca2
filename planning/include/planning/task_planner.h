#pragma once
// A task (task.json) to a manipulation problem: the cell, the robot, the object and its grasps,
// every candidate placement at the target (best first), and the samplers of intermediate places
// and hand-over poses, handed to the manipulation planner.
#include <memory>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/manipulation_planner.h"
#include "planning/plan.h"
#include "planning/task.h"

namespace cellplan::planning {

struct TaskSetup {
  Task task;
  std::shared_ptr<const geometry::RobotModel> robot;
  geometry::Scene scene;
  std::unique_ptr<geometry::CollisionWorld> world;
  // Held by pointer, as the world is: the problem points to both, so a moved set-up stays whole.
  std::shared_ptr<const ObjectModel> object;
  ManipulationProblem problem;
  std::string no_target_reason;  // set when the target has no placement at all
  double seconds = 0.0;          // loading, grasps, placements
};

struct TaskSetupOptions {
  double handover_clearance = 0.1;  // m above the largest surface where hand-over poses start
};

// The planner's options a task gives: its seed, time limit and allowed styles.
ManipulationOptions manipulationOptions(const Task& task);

// What a plan made from this set-up carries of its cell: the scene file and the object.
void describeCell(const TaskSetup& setup, Plan& plan);

// Throws InputError for a bad task, scene, robot or object file.
TaskSetup setUpTask(const Task& task, const TaskSetupOptions& options = {});
// The same in a given scene (a perceived one) instead of the task's scene file.
TaskSetup setUpTask(const Task& task, geometry::Scene scene, const TaskSetupOptions& options = {});

}  // namespace cellplan::planning

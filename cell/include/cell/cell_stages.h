#pragma once
// The stages of the cell job (cell_job.h runs them in a row; the operator console one at a time):
// a recording perceived and made ready for a task (in the robot's frame, the object's own pieces
// dropped, the target named on what was perceived), and the task planned in it.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "perception/perceive.h"
#include "planning/manipulation_planner.h"
#include "planning/task.h"
#include "planning/task_planner.h"

namespace cellplan::cell {

struct PerceivedTask {
  std::shared_ptr<const geometry::RobotModel> robot;  // the task's, loaded once: perception filtered it out
  perception::PerceivedCell cell;                     // scene and cloud in WAIST
  planning::Task task;                                // its target surface named as the perceived scene names it
  int object_pieces = 0;                              // perceived pieces taken as the object itself, dropped
  bool robot_placed = false;  // robot_at "auto": a virtual robot at the table, a demonstration task
};

// The task's robot is removed from the recording's frames (perception's robot filter, at the
// joint angles of its joint_states.txt or the robot's named pose "initial").
// robot_at "auto": a recording without a camera pose in WAIST gets a virtual HiroNX at its largest
// table, and the task's object is moved between two free spots of it; otherwise such a recording
// is refused (InputError). Throws InputError for a bad dataset or a target on no perceived surface.
PerceivedTask perceiveForTask(const perception::Dataset& dataset, planning::Task task, const std::string& robot_at,
                              const perception::PerceptionOptions& options = {},
                              const perception::Progress& progress = {});

// A target's surface as the perceived scene names it: the one given if it is there under the
// target point, else the highest surface under the point (what an operator clicking it means).
// Throws InputError when no surface is under the point.
void nameTargetSurface(const geometry::Scene& scene, planning::PlacementTarget& target);

struct PlannedTask {
  planning::TaskSetup setup;
  planning::ManipulationResult result;  // found false with the reason, also when the target has no placement
  double seconds = 0.0;                 // set-up and graph search
};

PlannedTask planTask(const planning::Task& task, geometry::Scene scene, std::uint64_t seed, double time_limit);

// The manipulation graph's picture: the Graphviz text written to `dot`, rendered to SVG beside
// it (same name, .svg) where Graphviz is installed. The SVG's path when it was made (an older
// one is removed first); the .dot is the record either way.
std::optional<std::filesystem::path> writeGraph(const std::filesystem::path& dot, const std::string& graphviz);

}  // namespace cellplan::cell

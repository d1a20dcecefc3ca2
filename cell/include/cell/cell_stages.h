#pragma once
// The stages of the cell job (cell_job.h runs them in a row; the operator console one at a time):
// a recording perceived and made ready for a task (in the robot's frame, the object's own pieces
// dropped, the target named on what was perceived), and the task planned in it.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "perception/model_registration.h"
#include "perception/perceive.h"
#include "planning/manipulation_planner.h"
#include "planning/task.h"
#include "planning/task_planner.h"

namespace cellplan::cell {

// A task that cannot be set up in the perceived cell (nothing perceived that the robot can grasp,
// no free spot to start from or put down at): the job ends with exit 1 and this reason, as a plan
// that cannot be found does; not bad input.
class TaskNotPossible : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The mass a perceived object is planned with when the user gives none: perception sees shape,
// not weight, and 0.5 kg (a full cereal box, a can of food) leaves a third of one HiroNX arm's
// 1.5 kg payload to spare. Said as assumed wherever the outcome is reported.
inline constexpr double kAssumedObjectMass = 0.5;

// Which robot and object a recording's task is about.
struct TaskObject {
  // "auto": a recording without a camera pose in WAIST gets a virtual HiroNX at its largest table;
  // empty: such a recording is refused.
  std::string robot_at;
  // A perceived object to move: "auto" (the one the robot can best grasp) or its id; empty: the
  // task's own object (under robot_at "auto", a virtual one put on a free spot of the table).
  std::string perceived;
  std::optional<double> mass;  // kg of the perceived object; kAssumedObjectMass when absent
  // Whether the task's target is the operator's (--target, a click): under robot_at "auto" only
  // such a target is kept; the task file's own is in its own cell's WAIST, not the virtual robot's.
  bool target_given = false;
  // A known model of the perceived object (--object-mesh), in mesh units times model_scale:
  // registered to what was seen of it (perception/model_registration.h), then planned with.
  std::filesystem::path model;
  double model_scale = 1.0;
  // Whether a target is chosen (a free spot) when the task has none; false: the operator gives it
  // later (the console).
  bool demo_target = true;
};

// What was moved, for the summary and the report: its id (a perceived object's, or the task
// object's name), where it came from ("perceived", "task", "virtual": the task's object put on a
// real recording's table), and its mass, and whether that was assumed.
struct MovedObject {
  std::string id, source;
  double mass_kg = 0.0;
  bool mass_assumed = false;
};

struct PerceivedTask {
  std::shared_ptr<const geometry::RobotModel> robot;  // the task's, loaded once: perception filtered it out
  perception::PerceivedCell cell;                     // scene and cloud in WAIST
  planning::Task task;                                // its target surface named as the perceived scene names it
  int object_pieces = 0;                              // perceived pieces taken as the object itself, dropped
  bool robot_placed = false;  // robot_at "auto": a virtual robot at the table, a demonstration task
  MovedObject object;
  std::optional<perception::ModelFit> fit;  // the known model's fit to the perceived object
  // A perceived object's mesh, relative to the perceived cell's folder: the task's object_mesh is
  // empty until the cell is written (writePerceivedCell) and it is set to the file there.
  std::filesystem::path object_mesh;
};

// The task's robot is removed from the recording's frames (perception's robot filter, at the
// joint angles of its joint_states.txt or the robot's named pose "initial").
// robot_at "auto": a recording without a camera pose in WAIST gets a virtual HiroNX at its largest
// table, and is perceived again in that WAIST (its unknown space an obstacle, as a posed one's);
// otherwise such a recording is refused (InputError).
// The object moved: a perceived one (object.perceived), taken out of the cell's obstacles where it
// stands; else the task's, dropped from the cell at its initial pose, or under robot_at "auto" put
// on a free spot of the table the right hand reaches. The target: the task's (a --target), else,
// for a perceived or virtual object, the nearest free spot 15 cm or more away that a hand reaches.
// With a known model (object.model), the perceived object is that model where it fits what was
// seen, set down on the support; a poor fit is TaskNotPossible with its numbers.
// Throws InputError for a bad dataset, an object id not perceived, an unreadable model or a target
// on no perceived surface; TaskNotPossible when nothing can be chosen.
PerceivedTask perceiveForTask(const perception::Dataset& dataset, planning::Task task, const TaskObject& object,
                              const perception::PerceptionOptions& options = {},
                              const perception::Progress& progress = {});
// Its two halves: the recording perceived for the task's robot (the task not yet in it), then the
// object and the target set up in that cell (its obstacles changed to match). A front end that
// writes the cell in between keeps it when the second fails.
PerceivedTask perceiveCell(const perception::Dataset& dataset, const planning::Task& task, const TaskObject& object,
                           const perception::PerceptionOptions& options = {},
                           const perception::Progress& progress = {});
void setUpTaskObject(PerceivedTask& perceived, planning::Task task, const TaskObject& object);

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

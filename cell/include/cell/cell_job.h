#pragma once
// The cell job as every front end runs it (`cellplan run`, `cellplan batch`, `cellplan bench`):
// a recording perceived for a task, the task planned in the perceived cell (or, without a
// recording, in the task's own scene file), the plan executed on the cell's controller. What
// each stage did, and how long it took, is in the result; what it wrote is in the job's folder.
// The operator console runs the same stages (cell_stages.h) one at a time, as the operator asks.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cell/cell_controller.h"
#include "cell/cell_stages.h"
#include "execution/execution_events.h"
#include "execution/executor.h"
#include "perception/dataset.h"

namespace cellplan::cell {

// Where a job (or the console's run of a stage) is.
enum class JobState { kIdle, kRunning, kDone, kStopped, kFailed };
const char* toString(JobState state);  // "idle", "running", "done", "stopped", "failed"

enum class CellStage { kPerception, kPlanning, kExecution };
const char* toString(CellStage stage);  // "perception", "planning", "execution"

// The object's pose as the controller observed it after an executed plan, against the planned
// placement: the outcome measured, never computed from the plan.
struct MeasuredPlacement {
  double error_mm = 0, error_deg = 0;
  std::string measured_by;  // the observer ("hironx-sim")
  std::string resting_on;   // the support surface it was seen resting on; empty: none (still held)
};
// Asks the controller; nullopt when it cannot observe the object or the plan handles none.
std::optional<MeasuredPlacement> measurePlacement(execution::Controller& controller, const planning::Plan& plan,
                                                  const geometry::Pose& target);
// In words: "object put down 0.3 mm, 0.1 deg from the planned placement, measured by hironx-sim
// (resting on table)", or "placement not measured: <controller> does not observe the object".
std::string describePlacement(const std::optional<MeasuredPlacement>& placement, const std::string& controller);

struct CellJobRequest {
  std::filesystem::path dataset;  // the recording; empty: the task is planned in its own scene file
  perception::DatasetOptions dataset_options;
  planning::Task task;  // read and checked by the caller, before the long perception
  TaskObject object;    // the robot's placement and the object moved, on a recording (cell_stages.h)
  perception::PerceptionOptions perception;
  std::optional<std::uint64_t> seed;  // the planner's; default the task's
  std::optional<double> time_limit;   // planner seconds; default the task's
  // The controller to execute on; its scene and robot, when empty, are the cell's. None: planned only.
  std::optional<ControllerChoice> controller;
  execution::ExecutionOptions execution;
};

struct CellJobEvents {
  std::function<void(CellStage, const std::string& what)> stage;  // a stage starts, said in words
  std::function<void(const std::string&)> note;                   // a reader's note on the recording
  perception::Progress perception;
  execution::ExecutionEvents execution;
};

struct CellJobResult {
  int exit = 0;        // 0 done; 1 the task cannot be done (no plan, execution stopped); 2 bad input
  std::string reason;  // why not, in words
  std::optional<CellStage> failed_stage;
  std::optional<PerceivedTask> perceived;  // with a recording
  std::optional<PlannedTask> planned;
  std::optional<execution::ExecutionResult> executed;
  std::string controller;                                                  // what it executed on, in words
  double perception_s = 0, planning_s = 0, timing_s = 0, execution_s = 0;  // timing: trajectory.json
  // Where the controller observed the object after the executed plan; absent when the controller
  // cannot observe it (ROS, .pos) or nothing was executed.
  std::optional<MeasuredPlacement> placement;

  bool ok() const { return exit == 0; }
};

// The executed plan's outcome in words: the placement error and who measured it, or that it was
// not measured and why (a controller that cannot observe the object). Empty when not executed.
std::string placementOutcome(const CellJobResult& result);

// Runs the job, writing into `work` (which must exist): cell/ (the perceived cell), graph.dot
// (and .svg), plan.json, trajectory.json and execution.log. A bad input (InputError) ends it
// with exit 2, a task that cannot be done (TaskNotPossible, no plan) or a controller that fails
// with exit 1, the reason given; anything else is thrown.
CellJobResult runCellJob(const CellJobRequest& request, const std::filesystem::path& work,
                         const CellJobEvents& events = {});

}  // namespace cellplan::cell

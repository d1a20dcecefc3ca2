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

struct CellJobRequest {
  std::filesystem::path dataset;  // the recording; empty: the task is planned in its own scene file
  perception::DatasetOptions dataset_options;
  planning::Task task;   // read and checked by the caller, before the long perception
  std::string robot_at;  // "auto": a recording without a camera pose gets a virtual robot (cell_stages.h)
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
  // The object where the plan puts it down against the planned placement, once executed.
  std::optional<double> placement_error_mm, placement_error_deg;

  bool ok() const { return exit == 0; }
};

// Runs the job, writing into `work` (which must exist): cell/ (the perceived cell), graph.dot
// (and .svg), plan.json, trajectory.json and execution.log. A bad input (InputError) ends it
// with exit 2, a task that cannot be done or a controller that fails with exit 1, the reason
// given; anything else is thrown.
CellJobResult runCellJob(const CellJobRequest& request, const std::filesystem::path& work,
                         const CellJobEvents& events = {});

}  // namespace cellplan::cell

#pragma once
// A cell job's summary, summary.json in its folder (written by `cellplan run` and by each job of
// `cellplan batch`, last, atomically: a folder with it is complete), and one line of a batch's
// summary.jsonl. Its fields:
//   format "cellplan.job_summary", version 1,
//   job        the job's name (its folder's),
//   dataset    the recording perceived (empty: the task was planned in its own scene),
//   task       the task file,
//   exit       0 done, 1 the task cannot be done, 2 bad input, 3 an internal error; 128+N when
//              the job's process ended by signal N (a crash, or killed at its time limit),
//   reason     why not, in words (empty when done),
//   stage      the stage it ended in: perception, planning, execution (empty when done),
//   perception_s, planning_s, execution_s   the stages' seconds (0: not reached),
//   object     what was moved: {id, source ("perceived": seen in the recording, "task": the task
//              file's, "virtual": the task's object put on a real recording's table), mass_kg,
//              mass_assumed} (absent before perception set it up, or without a recording: the task's),
//   robot_placed  whether the robot was virtual (--robot-at auto) (absent without a recording),
//   style, regrasps, steps    the plan's (absent without a plan),
//   placement_error_mm, placement_error_deg   where the controller observed the object after the
//              executed plan against the planned placement; null when it was not measured,
//   placement_measured_by   who measured them ("hironx-sim"), or "not measured" (a controller
//              that cannot observe the object: ROS, .pos); the three absent unless executed,
//   wall_s     the whole job's seconds.

#include <filesystem>
#include <optional>
#include <string>

#include "cell/cell_job.h"

namespace cellplan::cell {

struct JobSummary {
  std::string job, dataset, task;
  int exit = 0;
  std::string reason, stage;
  double perception_s = 0, planning_s = 0, execution_s = 0;
  std::optional<std::string> style;
  std::optional<int> regrasps, steps;
  std::optional<double> placement_error_mm, placement_error_deg;
  std::optional<std::string> placement_measured_by;
  std::optional<MovedObject> object;
  std::optional<bool> robot_placed;
  double wall_s = 0;
};

JobSummary summarise(const std::string& job, const CellJobRequest& request, const CellJobResult& result, double wall_s);

// One line of JSON, without the newline.
std::string toJsonLine(const JobSummary& summary);
// Throws InputError naming `where` for text that is not a job summary.
JobSummary parseJobSummary(const std::string& text, const std::string& where);

// summary.json, written atomically; read back (InputError when it is not one).
void writeJobSummary(const std::filesystem::path& file, const JobSummary& summary);
JobSummary readJobSummary(const std::filesystem::path& file);

}  // namespace cellplan::cell

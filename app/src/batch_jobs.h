#pragma once
// The jobs of `cellplan batch SOURCES...`: what each source stands for, as `run` and `bench` take
// their inputs.
//   a recording (any dataset perception opens: a TUM folder, a PCD file or a folder of PCD files
//       with poses.txt, a depth PNG, a ROS bag): perceived for its task, the one cell.yaml's
//       `tasks` names for it (by the recording's name), else --task (run's default task);
//   a task file (task.json): planned in its own scene file, as `cellplan plan` does;
//   a suite (a folder with tasks/): each of its tasks/*.json;
//   another folder: its recordings and task files, and those of its folders one level down (a
//       folder of PCD files without poses.txt is a folder of separate recordings); other files
//       are passed over.
// A job's name is its recording's (or task's) name and a hash of both paths, so that the same
// sources name the same jobs on every call (what makes a batch resumable).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cellplan::app {

struct BatchJob {
  std::string name;               // its folder under the batch's jobs/
  std::filesystem::path dataset;  // empty: a task planned in its own scene
  std::filesystem::path task;
};

struct BatchTasks {
  std::filesystem::path task;                                 // a recording's task by default
  std::map<std::string, std::filesystem::path> by_recording;  // cell.yaml's tasks: recording name -> task
};

// Every source's jobs, in the order given (a folder's sorted), each job once. Every task file is
// read and checked here, before any job runs. Throws InputError naming the source: one that does
// not exist, a file that is neither a recording nor a task, a folder with neither in it.
std::vector<BatchJob> batchJobs(const std::vector<std::string>& sources, const BatchTasks& tasks);

}  // namespace cellplan::app

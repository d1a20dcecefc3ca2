#pragma once
// The console's cell: the recording perceived, the plan to the operator's target, its execution
// on hironx-sim. Perception, planning and execution run one at a time on a worker thread (the
// requests return at once; the status tells how far the job is and, when it failed, why, in
// words). Every perception, plan and execution log is kept in the output folder.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "cell/cell_job.h"
#include "console/console.h"
#include "console/dataset_folder.h"
#include "planning/placement_planner.h"

namespace cellplan::console {

// A request that cannot be taken now (a job is running, there is no plan yet): HTTP 409.
class Conflict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CellSession {
 public:
  explicit CellSession(const ConsoleOptions& options);
  ~CellSession();  // stops the robot, waits for the job
  CellSession(const CellSession&) = delete;
  CellSession& operator=(const CellSession&) = delete;

  // Each checks its request (InputError for a bad one, Conflict when it cannot run now), then
  // starts the job and returns.
  void perceive(const std::string& dataset);
  // The object to move: a perceived one by its id (scene.json objects) in place of the task's; the
  // plan so far goes. InputError for an id not perceived.
  void pickObject(const std::string& object);
  void plan(planning::PlacementTarget target);
  void execute(bool resume);
  // What a Stop found and did.
  enum class Stopped { kNothingRunning, kBeforeMoving, kConfirmed };
  // Stops both arms at once (the controller's emergency stop, on a connection of its own with a
  // 2 s timeout) and confirms it: the controller answered, and the joint angles read back
  // kStillFor apart are the same. A run still connecting does not start moving (kBeforeMoving).
  // Throws ControllerError when the stop is not confirmed: kConnection when the controller could
  // not be told or did not answer, another code when it answered otherwise or the arms still
  // moved. Takes the session's mutex only to read the run's address: no job holds it for long.
  Stopped stop();
  static constexpr std::chrono::milliseconds kStillFor{20};
  static constexpr double kStillTolerance = 1e-5;  // rad
  void waitForJob();

  nlohmann::json status() const;
  nlohmann::json datasets() const;
  // The views the page draws; empty before there is a scene (or a plan).
  std::string sceneJson() const;
  std::string cloudBytes() const;
  std::string robotJson() const;
  std::string planJson() const;
  std::string graphSvg() const;

 private:
  struct Cell;
  struct PlanView;
  struct Execution;
  struct Job {
    std::string kind;
    cell::JobState state = cell::JobState::kIdle;
    std::string stage, error;
    std::size_t done = 0, total = 0;
    double seconds = 0;
  };

  void start(const std::string& kind, std::function<void()> work);
  void setUpObject(Cell& cell, const std::string& object);
  void work();
  void progress(const std::string& stage, std::size_t done = 0, std::size_t total = 0);
  void runPerception(const std::string& name, const std::filesystem::path& path);
  void runPlanning(planning::PlacementTarget target, std::shared_ptr<const Cell> cell);
  void runExecution(bool resume, std::shared_ptr<const PlanView> plan);

  ConsoleOptions options_;
  DatasetFolder folder_;
  std::string robot_json_;
  mutable std::mutex mutex_;
  Job job_;
  std::function<void()> pending_;
  bool quit_ = false;
  std::condition_variable wake_;
  std::thread worker_;
  std::shared_ptr<const Cell> cell_;
  std::shared_ptr<const PlanView> plan_;
  std::shared_ptr<Execution> execution_;  // a run holds its own reference: perception replaces it
  int scene_version_ = 0, plan_version_ = 0;
};

}  // namespace cellplan::console

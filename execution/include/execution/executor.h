#pragma once
// Runs a plan on a controller, step by step: each step's path is timed, sent to every joint group
// it moves (both arms together where both move), waited for, and the reached joint angles are
// checked against the command. A JSON line per step goes to the log as soon as the step ends,
// so nothing is lost. On a fault both arms are stopped and the failed step is reported; running
// again from that step (resume) continues from wherever the robot stopped on it.

#include <functional>
#include <optional>
#include <string>

#include "execution/controller.h"
#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

struct ExecutionOptions {
  TimingOptions timing;
  double sample_period = 0.05;  // s between the points sent to the controller
  double tolerance = 1e-3;      // rad (m for fingers) between commanded and reached
  std::size_t resume_from = 0;  // first step to run
  double resume_distance = 0.05;  // rad: farther than this from the step's path, a resume is refused
};

struct ExecutionResult {
  bool ok = false;
  std::size_t steps_done = 0;
  std::optional<std::size_t> failed_step;
  std::string reason;
  double motion_time = 0.0;  // s of commanded motion
};

// log: receives one JSON object per line (step results, faults); may be empty.
ExecutionResult executePlan(const geometry::RobotModel& robot, const planning::Plan& plan, Controller& controller,
                            const ExecutionOptions& options, const std::function<void(const std::string&)>& log);

// The waypoints still to go on a step from configuration q: q itself, then the step's waypoints
// after the point of the timed step nearest to q. What a resumed step follows. distance: the
// largest joint difference between q and that nearest point.
std::vector<Eigen::VectorXd> remainingPath(const TimedPath& step, const Eigen::VectorXd& q, double sample_period,
                                           double& distance);

}  // namespace cellplan::execution

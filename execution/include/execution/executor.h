#pragma once
// Runs a plan on a controller, step by step: before anything is sent, every step's motion is
// checked as the controller will execute it (MotionChecker: limits, self-collision, the cell);
// then each step's path is timed, sent to every joint group it moves (both arms together where
// both move), waited for, and the reached joint angles are checked against the command. A JSON
// line per step goes to the log as soon as the step ends, so nothing is lost. On a fault both arms
// are stopped and the failed step is reported, with whether the stop was confirmed (the
// controller answered it and the arms were then seen still) or not. Running again from that step
// (resume) starts from where the robot is, read from the controller: the servos switched back on
// after an alarm, and the motion from there onto the step's path checked like any other.

#include <functional>
#include <optional>
#include <string>

#include "execution/controller.h"
#include "execution/execution_events.h"
#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

struct ExecutionOptions {
  TimingOptions timing;
  double sample_period = 0.05;    // s between the points sent to the controller
  double tolerance = 1e-3;        // rad (m for fingers) between commanded and reached
  std::size_t resume_from = 0;    // first step to run
  bool resume = false;            // resuming after a fault: servos back on (an alarm reset) if off
  double resume_distance = 0.05;  // rad: farther than this from the step's path, a resume is refused
};

struct ExecutionResult {
  bool ok = false;
  bool refused = false;  // the plan failed its check: nothing at all was sent
  std::size_t steps_done = 0;
  std::optional<std::size_t> failed_step;
  std::string reason;
  bool stop_confirmed = false;  // after a fault: the stop answered and the arms seen still
  std::string stop;             // after a fault: how the stop went, in words
  double motion_time = 0.0;     // s of commanded motion
};

// events: receives the check, each step's result and a fault as they happen (jsonLog() makes the
// JSON log of them); may be empty.
ExecutionResult executePlan(const MotionChecker& checker, const planning::Plan& plan, Controller& controller,
                            const ExecutionOptions& options, const ExecutionEvents& events);

// Whether the arms are still: two readings of the joint angles `interval_s` apart agree within
// 1e-6. Throws ControllerError when the controller does not answer.
bool armsStill(Controller& controller, double interval_s = 0.1);

// The step a robot at q lies on: the first whose timed path passes within `distance` of q (a
// robot at the end of a step is on the next one). None when it lies on no step's path;
// `nearest` then names the step it is closest to and `off` how far (rad).
std::optional<std::size_t> stepAt(const geometry::RobotModel& robot, const planning::Plan& plan,
                                  const Eigen::VectorXd& q, const TimingLimits& limits, double sample_period,
                                  double distance, std::size_t* nearest = nullptr, double* off = nullptr);

// The waypoints still to go on a step from configuration q: q itself, then the step's waypoints
// after the point of the timed step nearest to q. What a resumed step follows. distance: the
// largest joint difference between q and that nearest point (rad; a finger's opening counts 25
// times its metres, so that 2 mm weigh as 0.05 rad: whether a hand is closed on the object tells
// steps that pass the same arm pose apart).
std::vector<Eigen::VectorXd> remainingPath(const geometry::RobotModel& robot, const TimedPath& step,
                                           const Eigen::VectorXd& q, double sample_period, double& distance);

}  // namespace cellplan::execution

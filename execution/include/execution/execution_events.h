#pragma once
// What the executor reports while a plan runs: one typed event per thing that happened, handed to
// a callback as it happens (a step's event as soon as the step ends, so nothing is lost). The JSON
// log (execution.log, `cellplan execute`'s output) is one reader of them; the console, which
// follows a run's progress, another.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <variant>

namespace cellplan::execution {

// The plan (from its first step to run) passed the motion check; nothing sent yet.
struct PlanChecked {
  std::size_t steps = 0;  // the steps to run
  bool cell = false;      // checked against the cell, not only limits and self-collision
  std::size_t collision_checks = 0;
  double seconds = 0.0;
};

// A resume switched the servos back on (after an alarm the operator cleared, or a stop).
struct ServosOn {
  bool alarm_reset = false;
};

// A step ran to its end: the reached joint angles matched the command.
struct StepDone {
  std::size_t step = 0;
  std::string kind, arm;
  double duration_s = 0.0;
  double max_error = 0.0;  // rad (m for fingers), reached against commanded
  bool resumed = false;    // started from where the robot was on the step, not its start
};

// A step failed, or the check refused the plan (then nothing was sent): both arms were stopped.
struct StepFault {
  std::size_t step = 0;
  std::optional<std::string> kind, arm;  // none when the step is past the plan's end
  int code = 0;                          // ControllerError's code
  std::string reason;
  bool motion_sent = false;     // whether any motion of the step had been sent
  bool stop_confirmed = false;  // the stop answered and the arms seen still
  std::string stop;             // how the stop went, in words
};

using ExecutionEvent = std::variant<PlanChecked, ServosOn, StepDone, StepFault>;
using ExecutionEvents = std::function<void(const ExecutionEvent&)>;

// The event as one JSON object on one line, without the newline: the execution log's format
// ({"status": "checked" | "servo on" | "done" | "fault", ...} with the fields above).
std::string jsonLine(const ExecutionEvent& event);

// A reader of the events that hands each one's JSON line to `log`.
ExecutionEvents jsonLog(std::function<void(const std::string&)> log);

}  // namespace cellplan::execution

#pragma once
// What `cellplan bench --suite` found: each task's run, and the suite's figures (success rate,
// planning times, re-grasps, styles, failures grouped by reason, infeasible tasks refused).

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace cellplan::app {

// A suite's infeasible tasks must be refused within this (s, the process's wall time).
inline constexpr double kRefusalSeconds = 10.0;

struct SuiteTaskRun {
  std::string name;
  bool expect_feasible = true;
  std::vector<std::string> needs;  // the task's suite block: what it is meant to test
  int plan_exit = -1;              // -1: killed at the wall limit
  bool timed_out = false;
  double seconds = 0.0;       // the plan's own planning time, else its process's wall time
  double wall_seconds = 0.0;  // the plan process, start-up included
  std::string style;          // when it planned
  int regrasps = 0;
  std::optional<bool> dry_run_ok;  // when it planned: whether the dry run passed the motion check
  std::string reason;              // why it failed (or why it was refused, for an infeasible task)

  bool solved() const { return plan_exit == 0; }
  bool succeeded() const { return solved() && dry_run_ok.value_or(false); }
};

// The value below which a share p (0..1) of the sorted values lies, linearly interpolated (p = 0.5:
// the median). v must not be empty.
double percentile(std::vector<double> v, double p);

// A reason with its numbers replaced by "N", so that failures alike group together.
std::string reasonGroup(const std::string& reason);

// The suite's figures and every task's run, as bench.json holds them.
nlohmann::json summariseSuite(const std::vector<SuiteTaskRun>& runs);

// The figures as a table.
void printSuiteSummary(const nlohmann::json& summary, std::ostream& out);

}  // namespace cellplan::app

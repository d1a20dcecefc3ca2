#pragma once
// `cellplan bench --suite DIR`: every task of a suite (DIR/tasks/*.json, sorted) planned by its own
// `cellplan plan` process, each pinned to one core so that its planning time is a one-core
// figure, a plan then checked by `cellplan execute --dry-run` (the independent motion and limit
// check); the suite's figures printed and written as JSON (suite_summary.h).

#include <string>

namespace cellplan::app {

// A task's plan process is killed past this wall time and counted as failed ("timeout").
inline constexpr double kSuiteTimeLimit = 60.0;

struct SuiteBenchInput {
  std::string suite;  // the folder holding tasks/
  int jobs = 0;       // tasks at a time; 0: one per core this process may use
  std::string out = "suite_bench.json";
  double time_limit = kSuiteTimeLimit;  // s of wall time per process
};

// Exit 0 once every task ran (whatever the rates). Throws InputError for a missing folder, a
// folder without tasks, a bad task file or output path.
int benchSuite(const SuiteBenchInput& in);

}  // namespace cellplan::app

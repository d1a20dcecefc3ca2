// The cellplan program's start-up, as every command pays it: `cellplan --help` started and waited
// for, 20 times (the median is the figure; issue 15). Nearly all of it is the dynamic loader
// binding the shared libraries the program links: Debian builds them with BIND_NOW, so each
// library's symbol relocations are resolved at start, used or not (perf: ~75 % in ld.so).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <stdexcept>
#include <string>

#include "test_paths.h"

extern char** environ;

namespace {

void runToEnd(const char* program, const char* argument) {
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
  char* argv[] = {const_cast<char*>(program), const_cast<char*>(argument), nullptr};
  pid_t pid = 0;
  const int failed = posix_spawn(&pid, program, &quiet, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&quiet);
  int status = 0;
  if (failed || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(std::string(program) + " " + argument + " did not run to a clean exit");
}

void CellplanHelp(benchmark::State& state) {
  for (auto _ : state) runToEnd(cellplan::test::cellplanProgram().c_str(), "--help");
}
BENCHMARK(CellplanHelp)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(20)
    ->ReportAggregatesOnly();

}  // namespace

BENCHMARK_MAIN();

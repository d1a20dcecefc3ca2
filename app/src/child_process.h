#pragma once
// A job in a process of its own, supervised from a single-threaded parent (`cellplan bench
// --suite`, `cellplan batch`): a crash or a hang of the job is the job's, never the parent's.
// The child is forked, not started afresh, so that a job finds the libraries already loaded
// and pays no start-up of its own; it may exec another program (a `cellplan plan` of the suite).
// Fork before starting any thread in the parent: a thread's lock held at the fork would never be
// released in the child.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cellplan::app {

class ChildProcess {
 public:
  // Forks; the child runs `body`, its return value the exit code (an exception: exit 3 with the
  // message on stderr). stdin from /dev/null, stdout and stderr into the files, pinned to `core`
  // when given, in a process group of its own, killed when the parent dies.
  ChildProcess(const std::function<int()>& body, const std::filesystem::path& out, const std::filesystem::path& err,
               std::optional<int> core = std::nullopt);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // a child still running is killed

  // The exit code once it has ended (128 + the signal that ended it); reaps it.
  std::optional<int> poll();
  // SIGKILL to its process group (the programs it started too), then reaped.
  void kill();
  pid_t pid() const { return pid_; }
  double seconds() const;  // since it started

 private:
  pid_t pid_ = -1;
  bool ended_ = false;
  std::chrono::steady_clock::time_point started_;
};

// A body that execs a program with its arguments (args[0] the program's path).
std::function<int()> execBody(std::vector<std::string> args);

// The cores this process may run on (one job on each by default).
std::vector<int> allowedCores();

// How a job's process ended, in words, from its exit code (poll()): "exit N", "killed (signal 9)",
// "crashed (signal 11)", "cellplan could not be run" (127).
std::string processEnd(int code);

}  // namespace cellplan::app

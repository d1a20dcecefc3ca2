#include "child_process.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>

namespace cellplan::app {

namespace {

// In the child: the rest of its setting, then the body. Never returns.
[[noreturn]] void runChild(const std::function<int()>& body, const std::filesystem::path& out,
                           const std::filesystem::path& err, std::optional<int> core, pid_t parent) {
  ::setpgid(0, 0);                          // its own group: a kill reaches the programs it starts (hironx-sim)
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);       // never outlive the supervisor
  if (::getppid() != parent) ::_exit(137);  // it died before the line above
  if (core) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(*core, &set);
    ::sched_setaffinity(0, sizeof(set), &set);
  }
  const int in = ::open("/dev/null", O_RDONLY);
  const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || o < 0 || e < 0) ::_exit(127);
  ::dup2(in, STDIN_FILENO), ::dup2(o, STDOUT_FILENO), ::dup2(e, STDERR_FILENO);
  int code = 3;
  try {
    code = body();
  } catch (const std::exception& ex) {
    std::cerr << "internal error: " << ex.what() << "\n";
  } catch (...) {
    std::cerr << "internal error: an exception that is not a std::exception\n";
  }
  std::cout.flush(), std::cerr.flush();
  // No destructors of the parent's objects run in the child: they are the parent's to run.
  ::_exit(code);
}

}  // namespace

ChildProcess::ChildProcess(const std::function<int()>& body, const std::filesystem::path& out,
                           const std::filesystem::path& err, std::optional<int> core)
    : started_(std::chrono::steady_clock::now()) {
  std::cout.flush(), std::cerr.flush();  // nothing buffered is written twice
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("cannot start a process: ") + std::strerror(errno));
  if (pid_ == 0) runChild(body, out, err, core, parent);
  ::setpgid(pid_, pid_);  // also here, so that a kill right after the fork finds the group
}

ChildProcess::~ChildProcess() {
  if (!ended_) kill();
}

std::optional<int> ChildProcess::poll() {
  int status = 0;
  if (ended_ || ::waitpid(pid_, &status, WNOHANG) != pid_) return std::nullopt;
  ended_ = true;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void ChildProcess::kill() {
  if (ended_) return;
  ::kill(-pid_, SIGKILL);
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
  ended_ = true;
}

double ChildProcess::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

std::function<int()> execBody(std::vector<std::string> args) {
  return [args]() mutable {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    return 127;
  };
}

std::vector<int> allowedCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cores;
  if (::sched_getaffinity(0, sizeof(set), &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) cores.push_back(c);
  if (cores.empty()) cores.push_back(0);
  return cores;
}

std::string processEnd(int code) {
  if (code == 127) return "cellplan could not be run";
  if (code == 128 + SIGKILL) return "killed (signal 9)";
  if (code > 128) return "crashed (signal " + std::to_string(code - 128) + ")";
  return "exit " + std::to_string(code);
}

}  // namespace cellplan::app

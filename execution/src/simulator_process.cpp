#include "execution/simulator_process.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "execution/controller.h"

namespace cellplan::execution {

ServerProcess::ServerProcess(const std::string& binary, const std::vector<std::string>& args) {
  int out[2];
  if (::pipe(out) != 0) throw ControllerError(ControllerError::kConnection, "cannot make a pipe for " + binary);
  pid_ = ::fork();
  if (pid_ == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the process (strictly: the thread) that started it
    // A parent that takes its signals on a thread of its own blocks them; the simulator must not
    // inherit that, or SIGINT and SIGTERM would not stop it.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::dup2(out[1], STDOUT_FILENO);
    ::close(out[0]);
    std::vector<std::string> all{binary};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  std::string line;
  char c;
  while (::read(out[0], &c, 1) == 1 && c != '\n') line += c;
  ::close(out[0]);
  const auto colon = line.rfind(':');
  if (colon == std::string::npos) {
    kill();
    throw ControllerError(ControllerError::kConnection, binary + " did not start (it said: '" + line + "')");
  }
  port_ = std::stoi(line.substr(colon + 1));
}

ServerProcess::~ServerProcess() { kill(); }

void ServerProcess::kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

bool ServerProcess::terminate(double timeout_s) {
  if (pid_ <= 0) return true;
  ::kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!alive()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill();
  return false;
}

bool ServerProcess::alive() {
  if (pid_ <= 0) return false;
  if (::waitpid(pid_, nullptr, WNOHANG) == 0) return true;
  pid_ = -1;  // reaped: its pid may be another process's from now on
  return false;
}

SimulatorProcess::SimulatorProcess(const std::string& binary, std::vector<std::string> args)
    : ServerProcess(binary, [&] {
        args.insert(args.begin(), {"--port", "0"});
        return args;
      }()) {}

SimulatorProcess::SimulatorProcess(const std::string& binary, double time_scale, const std::string& scene,
                                   const std::string& robot, const std::string& plan)
    : SimulatorProcess(binary, [&] {
        std::ostringstream scale;
        scale << time_scale;
        std::vector<std::string> args{"--time-scale", scale.str()};
        if (!scene.empty()) args.insert(args.end(), {"--scene", scene});
        if (!robot.empty()) args.insert(args.end(), {"--robot", robot});
        if (!plan.empty()) args.insert(args.end(), {"--plan", plan});
        return args;
      }()) {}

}  // namespace cellplan::execution

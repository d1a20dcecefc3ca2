#pragma once
// Server programs started as child processes, stopped when they go out of scope: hironx-sim on a
// free loopback port (what `cellplan run` and the console execute on), and for tests the console.
#include <string>
#include <vector>

namespace cellplan::execution {

// A server program run as a child process that says where it listens on its first line of
// output ("... HOST:PORT", as hironx-sim and `cellplan ui` do).
class ServerProcess {
 public:
  // args: everything after the binary. Throws ControllerError (connection) when the binary does
  // not start or report its port.
  ServerProcess(const std::string& binary, const std::vector<std::string>& args);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  void kill();
  bool alive();  // reaps the child when it has ended
  // SIGTERM, then up to timeout_s for it to end; true when it ended in time (else it is killed).
  bool terminate(double timeout_s);
  int pid() const { return pid_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }

 private:
  int pid_ = -1;
  int port_ = 0;
};

// hironx-sim on a free port.
class SimulatorProcess : public ServerProcess {
 public:
  SimulatorProcess(const std::string& binary, std::vector<std::string> args);
  // Running time_scale times faster than real time, checking commanded motion against a scene
  // (scene.json; empty: none) for a robot (its description file; empty: hironx-sim's default),
  // following the object of a plan (plan.json; empty: none) in the hands: what a cell's
  // execution runs on.
  SimulatorProcess(const std::string& binary, double time_scale, const std::string& scene,
                   const std::string& robot = "", const std::string& plan = "");
};

}  // namespace cellplan::execution

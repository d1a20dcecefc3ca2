#pragma once
// What the ROS tests share: a ROS master of their own on a free loopback port (rosmaster --core,
// never roscore: its rosout listens on every interface), everything bound to 127.0.0.1, stopped
// at the end; and programs run as children with their exit code and output.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace cellplan::test {

inline int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) != 0)
    throw std::runtime_error("no free port");
  ::close(fd);
  return ntohs(a.sin_port);
}

inline bool accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// A program run as a child, its stdout and stderr into one file.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::filesystem::path& output) : output_(output) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    const int failed = posix_spawnp(&pid_, args[0], &files, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    if (failed) throw std::runtime_error("cannot start " + argv[0]);
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // The exit code (128 + signal when killed); -1 when it is still running after timeout_s.
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  void terminate() {
    if (pid_ > 0) ::kill(pid_, SIGTERM);
  }
  void signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  std::string output() const {
    std::ifstream in(output_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::filesystem::path output_;
};

// Runs a program to its end: its exit code and output.
inline std::pair<int, std::string> run(const std::vector<std::string>& argv, const std::filesystem::path& output,
                                       double timeout_s) {
  Child c(argv, output);
  const int code = c.wait(timeout_s);
  return {code, c.output()};
}

// A master of the test's own. Sets ROS_MASTER_URI, ROS_IP and ROS_HOSTNAME for this process and
// its children. available() is false (with why()) when rosmaster is not installed.
class RosMaster {
 public:
  explicit RosMaster(const std::filesystem::path& log) {
    if (std::system("command -v rosmaster >/dev/null 2>&1") != 0) {
      why_ = "rosmaster is not installed (scripts/setup.sh installs ros-core)";
      return;
    }
    port_ = freeLoopbackPort();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::setenv("ROS_HOSTNAME", "127.0.0.1", 1);
    ::setenv("ROS_LOG_DIR", log.parent_path().c_str(), 1);
    process_ =
        std::make_unique<Child>(std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port_)}, log);
    for (int i = 0; i < 500 && !accepts(port_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!accepts(port_)) why_ = "rosmaster did not answer on port " + std::to_string(port_);
  }
  ~RosMaster() {
    if (process_) {
      process_->terminate();
      if (process_->wait(5.0) < 0) process_.reset();  // killed
    }
  }
  bool available() const { return why_.empty(); }
  const std::string& why() const { return why_; }
  int port() const { return port_; }

 private:
  int port_ = 0;
  std::string why_;
  std::unique_ptr<Child> process_;
};

}  // namespace cellplan::test

#pragma once
// A raw line-based connection to hironx-sim, to send what a well-behaved client would not (and
// to misbehave: never read, close abruptly), and its --record file, for tests and benchmarks.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::test {

class RawSocket {
 public:
  // receive_buffer: bytes of the kernel's receive buffer (0: the default), set before connecting
  // so that a client that never reads fills it soon.
  explicit RawSocket(int port, int receive_buffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      throw std::runtime_error("connect");
    }
    const int yes = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  }
  ~RawSocket() { close(); }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  void send(const std::string& bytes) { ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL); }

  // The next line, or nullopt when none comes within timeout_s or the server closed.
  std::optional<std::string> readLine(double timeout_s = 5.0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // The next line as JSON (discarded when none or not JSON).
  nlohmann::json readJson(double timeout_s = 5.0) {
    const auto line = readLine(timeout_s);
    return line ? nlohmann::json::parse(*line, nullptr, false) : nlohmann::json(nlohmann::json::value_t::discarded);
  }

  // A request and its answer (notifications skipped); discarded when no answer within timeout_s.
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nlohmann::json::object(),
                      double timeout_s = 5.0) {
    const int id = next_id_++;
    send(nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump() + "\n");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) return nlohmann::json(nlohmann::json::value_t::discarded);
      const nlohmann::json r = readJson(left);
      if (r.is_discarded() || (r.is_object() && r.value("id", nlohmann::json()) == id)) return r;
    }
  }

  // Whether the server has closed this connection within timeout_s (what it sent first is read and dropped).
  bool closedByServer(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char chunk[65536];
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return true;
    }
    return false;
  }

  // Gone at once, the way a killed process's connection goes: a reset instead of an orderly close.
  void reset() {
    const linger hard{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
    close();
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  std::string buffer_;
  int next_id_ = 1;
};

// Subscribers that never read. hironx-sim drops each a few seconds after it stops reading (its
// buffers full, then 2 s behind), so keep() opens a new one every second: there is always one
// whose unread joint states pile up.
class NeverReadingSubscribers {
 public:
  explicit NeverReadingSubscribers(int port) : port_(port) { keep(); }
  void keep() {
    if (!sockets_.empty() && std::chrono::steady_clock::now() - last_ < std::chrono::seconds(1)) return;
    sockets_.push_back(std::make_unique<RawSocket>(port_, 4096));
    sockets_.back()->send(R"({"jsonrpc": "2.0", "id": 1, "method": "subscribe", "params": {"period": 0.005}})"
                          "\n");
    last_ = std::chrono::steady_clock::now();
  }

 private:
  int port_;
  std::vector<std::unique_ptr<RawSocket>> sockets_;
  std::chrono::steady_clock::time_point last_;
};

// Wall-clock milliseconds since the epoch, the clock of hironx-sim's --record.
inline std::int64_t wallMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One group's values out of the robot's joint angles (a getJointAngles answer's "angles").
inline std::vector<double> groupAngles(const geometry::RobotModel& robot, const nlohmann::json& angles,
                                       const char* group) {
  std::vector<double> values;
  for (int v : robot.groupNamed(group).variables) values.push_back(angles.at(v).get<double>());
  return values;
}

// A group where the robot starts, its first joint moved by delta: a simple motion to command.
inline std::vector<double> movedFromDefault(const geometry::RobotModel& robot, const char* group, double delta) {
  auto q = groupAngles(robot, robot.defaultConfiguration(), group);
  q[0] += delta;
  return q;
}

// The stops recorded so far (hironx-sim --record FILE), in order.
inline std::vector<nlohmann::json> readStops(const std::string& file) {
  std::vector<nlohmann::json> stops;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) stops.push_back(nlohmann::json::parse(line, nullptr, false));
  return stops;
}

}  // namespace cellplan::test

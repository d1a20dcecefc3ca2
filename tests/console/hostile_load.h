#pragma once
// Hostile clients of an HTTP server on a loopback port, for the console's Stop tests and
// benchmark: idle keep-alive connections (one request answered, then silence) and slowloris
// connections (a request head sent one byte at a time). A connection the server closes is opened
// again, so the load stays on for as long as the object lives. Everything ends, and every socket
// is closed, when it goes out of scope.
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace cellplan::test {

// A TCP connection to 127.0.0.1:port (-1 when refused).
inline int connectLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Whether the peer closed the connection within `wait` (reading and dropping what it sent).
inline bool closedWithin(int fd, std::chrono::milliseconds wait) {
  const auto until = std::chrono::steady_clock::now() + wait;
  char buffer[4096];
  for (auto now = std::chrono::steady_clock::now(); now < until; now = std::chrono::steady_clock::now()) {
    pollfd p{fd, POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - now);
    if (::poll(&p, 1, static_cast<int>(left.count()) + 1) <= 0) continue;
    if (::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT) <= 0) return true;
  }
  return false;
}

class HostileLoad {
 public:
  // `idle` keep-alive connections and `slow` slowloris ones, each sending a byte every `interval`.
  HostileLoad(int port, int idle, int slow, std::chrono::milliseconds interval) : port_(port) {
    for (int i = 0; i < idle; ++i) threads_.emplace_back([this] { idleClient(); });
    for (int i = 0; i < slow; ++i) threads_.emplace_back([this, interval] { slowClient(interval); });
  }
  ~HostileLoad() {
    running_ = false;
    for (auto& t : threads_) t.join();
  }
  HostileLoad(const HostileLoad&) = delete;
  HostileLoad& operator=(const HostileLoad&) = delete;

  int reconnects() const { return reconnects_; }  // connections the server closed and were opened again

 private:
  std::string head(const std::string& path) const {
    return "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\nConnection: keep-alive\r\n";
  }
  // Sleeps up to `d` in short slices; false once the load ends.
  bool pause(std::chrono::milliseconds d) const {
    const auto until = std::chrono::steady_clock::now() + d;
    while (running_ && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return running_;
  }

  void idleClient() {
    while (running_) {
      const int fd = connectLoopback(port_);
      if (fd >= 0) {
        const std::string request = head("/api/status") + "\r\n";
        ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
        // Reads the answer and then nothing more, until the server closes the connection.
        while (running_ && !closedWithin(fd, std::chrono::milliseconds(100))) {
        }
        ::close(fd);
        ++reconnects_;
      }
      pause(std::chrono::milliseconds(50));
    }
  }

  void slowClient(std::chrono::milliseconds interval) {
    const std::string request = head("/api/status") + "X-Slow: " + std::string(64, 'a') + "\r\n\r\n";
    while (running_) {
      const int fd = connectLoopback(port_);
      if (fd >= 0) {
        for (std::size_t i = 0; i < request.size() && pause(interval); ++i)
          if (::send(fd, &request[i], 1, MSG_NOSIGNAL) != 1) break;  // closed by the server
        ::close(fd);
        ++reconnects_;
      }
      pause(std::chrono::milliseconds(50));
    }
  }

  int port_;
  std::atomic<bool> running_{true};
  std::atomic<int> reconnects_{0};
  std::vector<std::thread> threads_;
};

}  // namespace cellplan::test

#include "http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <iostream>
#include <system_error>
#include <thread>

namespace cellplan::console {

namespace {

using Clock = HttpServer::Clock;

int millisecondsUntil(Clock::time_point t) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(t - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(left, 0, 100));  // short slices: a deadline is never overslept
}

// A connection's bytes, read and written within the current request's deadlines (cpp-httplib's
// own stream has a timeout per read, which a byte every few seconds never trips). Reads are
// buffered: the request line and headers are read a byte at a time.
class DeadlineStream : public httplib::Stream {
 public:
  explicit DeadlineStream(socket_t fd) : fd_(fd) {}

  // Waits up to `idle` for the next request (its first byte), while the server listens.
  bool waitForRequest(Clock::duration idle, const std::atomic<socket_t>& listening) {
    if (begin_ < end_) return true;  // pipelined: already here
    return ready(POLLIN, Clock::now() + idle, &listening);
  }
  // The request has begun: all of it is read by `read_by` and its answer sent by `write_by`, and
  // at most `max_bytes` are read for it.
  void beginRequest(Clock::time_point read_by, Clock::time_point write_by, std::size_t max_bytes) {
    read_by_ = read_by, write_by_ = write_by, bytes_left_ = max_bytes;
  }

  bool is_readable() const override { return begin_ < end_ || ready(POLLIN, read_by_); }
  bool is_writable() const override { return ready(POLLOUT, write_by_); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (begin_ == end_) {
      if (bytes_left_ == 0 || !ready(POLLIN, read_by_)) return -1;
      const ssize_t n = ::recv(fd_, buffer_, std::min(sizeof buffer_, bytes_left_), MSG_DONTWAIT);
      if (n <= 0) return -1;
      begin_ = 0, end_ = static_cast<std::size_t>(n), bytes_left_ -= end_;
    }
    const std::size_t n = std::min(size, end_ - begin_);
    std::copy_n(buffer_ + begin_, n, ptr);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    for (std::size_t sent = 0; sent < size;) {
      if (!ready(POLLOUT, write_by_)) return -1;
      const ssize_t n = ::send(fd_, ptr + sent, size - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n < 0 && errno != EAGAIN && errno != EINTR) return -1;
      if (n > 0) sent += static_cast<std::size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { address(::getpeername, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address(::getsockname, ip, port); }
  socket_t socket() const override { return fd_; }

 private:
  // Whether the socket is ready for `events` before `deadline` (and, when given, while the
  // server listens). A closed or reset socket is "ready": the read or write then fails.
  bool ready(short events, Clock::time_point deadline, const std::atomic<socket_t>* listening = nullptr) const {
    while (Clock::now() < deadline && (!listening || *listening != INVALID_SOCKET)) {
      pollfd p{fd_, events, 0};
      const int r = ::poll(&p, 1, std::max(1, millisecondsUntil(deadline)));
      if (r > 0) return true;
      if (r < 0 && errno != EINTR) return false;
    }
    return false;
  }

  void address(int (*query)(int, sockaddr*, socklen_t*), std::string& ip, int& port) const {
    sockaddr_storage a{};
    socklen_t length = sizeof a;
    ip.clear(), port = 0;
    if (query(fd_, reinterpret_cast<sockaddr*>(&a), &length) != 0) return;
    char text[INET6_ADDRSTRLEN] = "";
    if (a.ss_family == AF_INET) {
      const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
      ::inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text);
      port = ntohs(v4.sin_port);
    } else if (a.ss_family == AF_INET6) {
      const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
      ::inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text);
      port = ntohs(v6.sin6_port);
    }
    ip = text;
  }

  socket_t fd_;
  char buffer_[4096];
  std::size_t begin_ = 0, end_ = 0, bytes_left_ = 0;
  Clock::time_point read_by_, write_by_;
};

// A thread for every accepted connection (HttpServer::admit bounds how many stay open).
// shutdown() waits for them: each ends within its deadlines once the server stops listening.
class ThreadPerConnection : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> serve) override {
    {
      std::lock_guard lock(mutex_);
      ++running_;
    }
    try {
      std::thread([this, serve = std::move(serve)]() mutable {
        serve();
        serve = nullptr;
        std::lock_guard lock(mutex_);
        if (--running_ == 0) ended_.notify_all();
      }).detach();
    } catch (const std::system_error& e) {
      // Out of threads: the connection is left unanswered (its socket is inside `serve`, which
      // cpp-httplib made). Serving it here instead would stop the accepting of every other.
      std::cerr << "cellplan ui: no thread for a connection (" << e.what() << ")\n";
      std::lock_guard lock(mutex_);
      --running_;
    }
  }
  void shutdown() override {
    std::unique_lock lock(mutex_);
    ended_.wait(lock, [this] { return running_ == 0; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable ended_;
  std::size_t running_ = 0;
};

}  // namespace

thread_local HttpServer::Connection* HttpServer::current_ = nullptr;

HttpServer::HttpServer(std::size_t max_body) : max_request_bytes_(max_body + kHeadBytes) {
  new_task_queue = [] { return new ThreadPerConnection; };
  set_payload_max_length(max_body);
  set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (current_) setAnswering(*current_, true);
    return check_ ? check_(req, res) : HandlerResponse::Unhandled;
  });
}

int HttpServer::listenOn(const std::string& host, int port) {
  const int bound = port == 0 ? bind_to_any_port(host) : (bind_to_port(host, port) ? port : -1);
  if (bound <= 0 || ::listen(svr_sock_, SOMAXCONN) != 0) return -1;
  return bound;
}

void HttpServer::setRequestCheck(HandlerWithResponse check) { check_ = std::move(check); }

bool HttpServer::admit(Connection& connection) {
  std::lock_guard lock(mutex_);
  std::size_t open = 0;
  Connection* longest_waiting = nullptr;
  for (Connection* other : connections_) {
    if (other->fd == INVALID_SOCKET) continue;  // already closed for another newcomer
    ++open;
    if (!other->answering && (!longest_waiting || other->waiting_since < longest_waiting->waiting_since))
      longest_waiting = other;
  }
  if (open >= kConnections) {
    if (!longest_waiting) return false;          // every one is being answered: this one is dropped
    ::shutdown(longest_waiting->fd, SHUT_RDWR);  // its thread wakes, fails its read and retires it
    longest_waiting->fd = INVALID_SOCKET;
  }
  connections_.push_back(&connection);
  return true;
}

void HttpServer::setAnswering(Connection& connection, bool answering) {
  std::lock_guard lock(mutex_);
  connection.answering = answering;
  connection.waiting_since = Clock::now();
}

void HttpServer::retire(const Connection& connection) {
  std::lock_guard lock(mutex_);
  connections_.remove(const_cast<Connection*>(&connection));
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  Connection connection{sock, false, Clock::now()};
  if (admit(connection)) {
    const int on = 1;
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);  // a small answer is sent at once
    DeadlineStream stream(sock);
    current_ = &connection;
    for (std::size_t served = 0; served < kRequestsPerConnection; ++served) {
      if (!stream.waitForRequest(kIdle, svr_sock_)) break;
      const auto begun = Clock::now();
      stream.beginRequest(begun + kReceive, begun + kReceive + kSend, max_request_bytes_);
      bool closed = false, ok = false;
      try {
        ok = process_request(stream, served + 1 == kRequestsPerConnection, closed, nullptr);
      } catch (...) {
        // A handler's exception is answered by the exception handler; one from the error or
        // exception handler itself ends this connection, never the console.
      }
      setAnswering(connection, false);
      if (!ok || closed) break;
    }
    current_ = nullptr;
    retire(connection);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return true;
}

}  // namespace cellplan::console

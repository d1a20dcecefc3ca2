#pragma once
// The console's HTTP server: cpp-httplib's request parsing and routing, with its own connection
// handling, so that no client, however slow or idle, can keep a Stop waiting.
//
// cpp-httplib's own model gives each connection a worker of a pool of as many threads as cores
// for as long as the connection lives, and reads a request with a timeout per read only: 8
// clients sending a header byte every 3 s, or 50 idle keep-alive connections, held every worker
// and left POST /api/stop unanswered for 28-120 s. Here instead:
//  - every connection has a thread of its own from the moment it is accepted (nothing queues
//    behind another connection);
//  - a request must arrive whole (head and body) within kReceive of its first byte, and at most
//    max_body + kHeadBytes bytes of it are read: a slow sender is dropped, not waited for;
//  - its answer must be sent within kSend; an idle keep-alive connection is closed after kIdle;
//  - at most kConnections are open: past that, the one that has waited longest for its next
//    request (an idle or slow client: never one whose request is being answered) is closed for
//    the newcomer, and the listening socket's backlog is the system's largest (cpp-httplib's is 5:
//    a burst of connections filled it, and a Stop's connection waited a second for the client to
//    try again). Requests being answered are short (the handlers only read the session's state
//    or start a job), so a new connection, a Stop among them, always gets a thread at once.
// The Stop handler itself takes no lock a job holds for long (CellSession::stop).

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <list>
#include <mutex>
#include <string>

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers included after it.
#include <httplib.h>

namespace cellplan::console {

class HttpServer : public httplib::Server {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::seconds kIdle{2};     // a keep-alive connection waits this long for its next request
  static constexpr std::chrono::seconds kReceive{2};  // a request's head and body arrive within this of its first byte
  static constexpr std::chrono::seconds kSend{10};    // its answer is sent within this
  static constexpr std::size_t kHeadBytes = 64 * 1024;
  static constexpr std::size_t kConnections = 128;
  static constexpr std::size_t kRequestsPerConnection = 100;

  // max_body: the bytes a request body may have (larger: 413).
  explicit HttpServer(std::size_t max_body);

  // Listens on host:port (0: any free port); the port, or -1 when it cannot.
  int listenOn(const std::string& host, int port);

  // What runs before routing for every request (the Host and Origin checks): installed by this
  // class's own pre-routing handler, which first marks the connection as being answered.
  void setRequestCheck(HandlerWithResponse check);

 private:
  struct Connection {
    socket_t fd;
    bool answering = false;  // its request has arrived: never evicted
    Clock::time_point waiting_since;
  };
  bool process_and_close_socket(socket_t sock) override;
  bool admit(Connection& connection);
  void setAnswering(Connection& connection, bool answering);
  void retire(const Connection& connection);

  static thread_local Connection* current_;  // the one this thread serves

  std::size_t max_request_bytes_;
  HandlerWithResponse check_;
  std::mutex mutex_;
  std::list<Connection*> connections_;
};

}  // namespace cellplan::console

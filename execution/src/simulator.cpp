// hironx-sim's server. Three threads, and who owns what:
// - the event loop (runSimulator's thread) owns every socket and client: one poll() over the
//   listener, a wake pipe and all clients; it reads requests, answers the quick ones at once,
//   holds waits until their group is idle, streams joint states, and writes through each
//   client's bounded outgoing queue on non-blocking sockets. It never blocks on a client.
// - the interpolation thread advances the motion model in real time; it never touches a socket.
// - the checker thread validates motion commands (limits, collisions: many ms for a long
//   sequence) and queues them, so that neither the loop nor the motion waits behind a check.
// The only shared state is the motion model (its mutex, held briefly) and the checker's job and
// result queues (their mutex, held briefly). No lock is held while joining, sending or sleeping.

#include "execution/simulator.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "execution/command_check.h"
#include "execution/controller.h"
#include "geometry/errors.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "planning/plan.h"
#include "simulator_motion.h"

namespace cellplan::execution {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxLine = kMaxRequestBytes;    // bytes of one request line
constexpr int kMaxDepth = 16;                         // nesting of a request (a sequence's angles need 4)
constexpr double kTickSeconds = 0.005;                // real time between interpolation steps
constexpr double kMaxTm = 3600.0;                     // s: the longest segment a command may ask for
constexpr std::size_t kMaxUnsent = 1 << 20;           // bytes a client may leave unread before it is dropped
constexpr auto kMaxBehind = std::chrono::seconds(2);  // how old its oldest unread line may get
constexpr auto kOverLimitGrace = std::chrono::seconds(1);
constexpr std::size_t kMaxOverLimit = 64;  // over-limit connections served at once (see simulator.h)
constexpr int kLinesPerTurn = 64;          // requests of one client per loop turn: no client hogs the loop
constexpr int kSendBuffer = 64 << 10;      // a small kernel buffer: a client that stops reading is seen in seconds

std::atomic<bool> stop_requested{false};
int wake_write_fd = -1;  // the loop's wake pipe: signals and finished checks write a byte
void wake() {
  const char b = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_write_fd, &b, 1);  // a full pipe is awake already
}
void onSignal(int) {
  stop_requested = true;
  wake();
}

// Requests can carry any bytes, and error messages quote them: never let invalid UTF-8 throw.
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json errorResponse(const json& id, int code, const std::string& message) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}};
}

// Brackets nested deeper than limit, outside strings: such a line is refused before the parser
// sees it (one 200 KB line of brackets used to bring the server down).
bool nestedDeeperThan(const std::string& line, int limit) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char ch : line) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (ch == '\\')
        escaped = true;
      else if (ch == '"')
        in_string = false;
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      if (++depth > limit) return true;
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
  return false;
}

[[noreturn]] void invalid(const std::string& what) { throw ControllerError(kInvalidParams, what); }

// A number parameter, finite and within [lo, hi]; fallback when absent (none: required).
double number(const json& params, const char* key, double lo, double hi, std::optional<double> fallback = {}) {
  if (!params.contains(key)) {
    if (fallback) return *fallback;
    invalid(std::string("missing '") + key + "'");
  }
  const json& v = params[key];
  const double x = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream why;
    why << "'" << key << "' must be a number in [" << lo << ", " << hi << "]";
    invalid(why.str());
  }
  return x;
}

// A segment's duration: finite, positive, at most kMaxTm.
double duration(const json& v) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0.0) || v.get<double>() > kMaxTm) {
    invalid("a segment's time must be a number in (0, 3600] s");
  }
  return v.get<double>();
}

Eigen::VectorXd vector(const json& j) {
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Wall-clock milliseconds since the epoch: what a test compares with when it killed a client.
std::int64_t wallMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Every stop, one JSON line each, flushed at once (--record), and a line on stderr.
class StopLog {
 public:
  explicit StopLog(const std::string& path) {
    if (path.empty()) return;
    file_.open(path, std::ios::app);
    if (!file_) throw geometry::InputError("--record " + path + ": cannot open for writing: " + std::strerror(errno));
  }

  // From the event loop and the interpolation thread (a strained object).
  void write(const std::string& cause, const std::string& detail, int client, const sim::StopResult& r) {
    std::lock_guard lock(mutex_);
    const auto& q = r.state.q;
    json line{{"cause", cause},
              {"detail", detail},
              {"client", client},
              {"wall_ms", wallMs()},
              {"sim_time", r.state.time},
              {"moving", r.moving},
              {"angles", std::vector<double>(q.data(), q.data() + q.size())}};
    std::cerr << "hironx-sim: stop (" << cause << (detail.empty() ? "" : ": " + detail) << ", client " << client
              << ") at sim time " << r.state.time << " s, " << (r.moving ? "was moving" : "nothing was moving") << "\n";
    if (file_.is_open()) file_ << dump(line) << std::endl;
  }

 private:
  std::mutex mutex_;
  std::ofstream file_;
};

// Motion commands, checked and queued off the event loop (sim::CommandQueue); the loop collects
// the answers when the wake pipe says some are ready.
class Checker {
 public:
  struct Job {
    int client;
    json id;
    std::vector<sim::GroupMotion> motion;
  };
  struct Done {
    int client;
    json id;
    std::optional<ControllerError> error;
  };

  explicit Checker(sim::MotionModel& model) : commands_(model) {}

  void submit(Job job) {
    commands_.submit(job.client, std::move(job.motion),
                     [this, client = job.client, id = job.id](std::optional<ControllerError> error) {
                       {
                         std::lock_guard lock(mutex_);
                         done_.push_back({client, id, std::move(error)});
                       }
                       wake();
                     });
  }

  std::vector<Done> finished() {
    std::lock_guard lock(mutex_);
    return std::exchange(done_, {});
  }

 private:
  std::mutex mutex_;
  std::vector<Done> done_;
  sim::CommandQueue commands_;  // last: its thread answers into done_, and is joined first
};

struct Client {
  int fd = -1;
  int id = 0;
  bool over_limit = false;  // served only emergencyStop and getJointAngles, closed after kOverLimitGrace
  Clock::time_point connected, last_request;
  std::string in;                 // bytes of a line not yet complete
  bool discarding = false;        // inside an oversized line: skip to its end
  std::deque<std::string> lines;  // complete lines waiting for the request in progress
  std::size_t lines_bytes = 0;
  int handled_this_turn = 0;
  struct Unsent {
    std::string bytes;
    Clock::time_point queued;
  };
  std::deque<Unsent> out;  // the front may be partly sent (out_offset bytes)
  std::size_t out_offset = 0, out_bytes = 0;
  double period = 0.0;  // joint-state stream period, simulated s; 0: not subscribed
  double last_streamed = -std::numeric_limits<double>::infinity();
  int motion_commands = 0;
  double watchdog_s = 0.0;  // acquireControl's heartbeat: a request at least this often while in control; 0: none
  // The one request in progress, answered later: a wait for a group, a check, or a --delay-ms.
  enum class Pending { kNone, kWait, kCheck, kDelay } pending = Pending::kNone;
  json pending_id;
  const geometry::JointGroup* wait_for = nullptr;
  Clock::time_point due;
  std::string delayed_line;
  // Set when it must go: "controller disconnected" (the client went) or "dropped" (we close it).
  std::string close_cause, close_detail;
};

class Server {
 public:
  Server(const SimulatorOptions& options, sim::MotionModel& model, StopLog& log, Checker& checker, int listener,
         int wake_read_fd)
      : options_(options), model_(model), log_(log), checker_(checker), listener_(listener), wake_fd_(wake_read_fd) {
    for (int v = 0; v < model.robot().variableCount(); ++v) names_.push_back(model.robot().variableName(v));
  }

  ~Server() {
    for (auto& [id, c] : clients_) ::close(c.fd);
  }

  void run() {
    std::vector<pollfd> fds;
    std::vector<Client*> polled;
    while (!stop_requested) {
      fds.assign({{wake_fd_, POLLIN, 0}, {listener_, POLLIN, 0}});
      polled.clear();
      for (auto& [id, c] : clients_) {
        const short events =
            static_cast<short>(POLLRDHUP | (c.lines_bytes < kMaxLine ? POLLIN : 0) | (c.out.empty() ? 0 : POLLOUT));
        fds.push_back({c.fd, events, 0});
        polled.push_back(&c);
      }
      // The timeout paces waits, streams and time-outs: one interpolation step.
      ::poll(fds.data(), fds.size(), static_cast<int>(kTickSeconds * 1000));
      if (fds[0].revents & POLLIN) {
        char drain[256];
        while (::read(wake_fd_, drain, sizeof drain) > 0) {
        }
      }
      if (fds[1].revents & POLLIN) acceptAll();
      for (std::size_t i = 0; i < polled.size(); ++i) {
        Client& c = *polled[i];
        const short r = fds[i + 2].revents;
        c.handled_this_turn = 0;
        // What a client sent before it closed is still read and served (a last emergencyStop).
        if (r & POLLERR)
          gone(c, "connection broken");
        else if ((fds[i + 2].events & POLLIN) && (r & (POLLIN | POLLRDHUP | POLLHUP)))
          receive(c);
        else if (r & (POLLRDHUP | POLLHUP))
          gone(c, "connection closed");
      }
      for (auto& d : checker_.finished()) {
        const auto it = clients_.find(d.client);
        if (it == clients_.end()) continue;  // it went meanwhile
        it->second.pending = Client::Pending::kNone;
        if (d.error)
          send(it->second, errorResponse(d.id, d.error->code(), d.error->what()));
        else
          send(it->second, result(d.id, true));
      }
      const auto now = Clock::now();
      for (auto& [id, c] : clients_) progress(c, now);
      stream();
      for (auto& [id, c] : clients_) {
        enforceLimits(c, now);
        flush(c);
      }
      for (auto it = clients_.begin(); it != clients_.end();) {
        if (it->second.close_cause.empty()) {
          ++it;
        } else {
          close(it->second);
          it = clients_.erase(it);
        }
      }
    }
  }

 private:
  static json result(const json& id, const json& r) { return {{"jsonrpc", "2.0"}, {"id", id}, {"result", r}}; }

  std::size_t regularClients() const {
    std::size_t n = 0;
    for (const auto& [id, c] : clients_) n += !c.over_limit;
    return n;
  }

  void acceptAll() {
    for (int k = 0; k < 64; ++k) {  // bounded: the rest wait for the next turn
      const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      const int yes = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
      ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &kSendBuffer, sizeof kSendBuffer);
      const bool over = regularClients() >= options_.max_clients;
      if (over && clients_.size() - regularClients() >= kMaxOverLimit) {
        const std::string busy = dump(errorResponse(nullptr, ControllerError::kBusy, "too many clients")) + "\n";
        [[maybe_unused]] const ssize_t n = ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        ::close(fd);
        continue;
      }
      Client& c = clients_[next_id_];
      c.fd = fd, c.id = next_id_++, c.over_limit = over;
      c.connected = c.last_request = Clock::now();
    }
  }

  void gone(Client& c, const std::string& why) {
    if (c.close_cause.empty()) c.close_cause = "controller disconnected", c.close_detail = why;
  }
  void drop(Client& c, const std::string& why) {
    if (!c.close_cause.empty()) return;
    c.close_cause = "dropped", c.close_detail = why;
    std::cerr << "hironx-sim: client " << c.id << " dropped: " << why << "\n";
  }

  // A controller that loses its client stops the arms, as a real controller's watchdog does.
  void close(Client& c) {
    ::close(c.fd);
    if (model_.release(c.id)) log_.write(c.close_cause, c.close_detail, c.id, model_.stop(nullptr));
  }

  void receive(Client& c) {
    char chunk[65536];
    const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
    if (n == 0) {
      // A stop sent as the last words of a client, without the newline, is served all the same.
      if (!c.discarding && isEmergencyStop(c.in)) handleLine(c, c.in);
      return gone(c, "connection closed");
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) gone(c, std::strerror(errno));
      return;
    }
    c.in.append(chunk, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl; (nl = c.in.find('\n', start)) != std::string::npos; start = nl + 1) {
      std::string line = c.in.substr(start, nl - start);
      if (std::exchange(c.discarding, false)) continue;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      c.last_request = Clock::now();
      // An emergency stop is never queued behind the request in progress.
      if (c.pending == Client::Pending::kNone && c.lines.empty()) {
        takeLine(c, line);
      } else if (isEmergencyStop(line)) {
        handleLine(c, line);
      } else {
        c.lines_bytes += line.size();
        c.lines.push_back(std::move(line));
      }
    }
    c.in.erase(0, start);
    if (c.in.size() > kMaxLine) {
      c.in.clear();
      c.discarding = true;
      send(c, errorResponse(nullptr, -32600, "request longer than 1 MiB"));
    }
  }

  static bool isEmergencyStop(const std::string& line) {
    if (line.find("emergencyStop") == std::string::npos || nestedDeeperThan(line, kMaxDepth)) return false;
    const json r = json::parse(line, nullptr, false);
    return r.is_object() && r.contains("method") && r["method"] == "emergencyStop";
  }

  // A line taken in turn: handled now, or after --delay-ms, or queued when this turn had enough.
  void takeLine(Client& c, const std::string& line) {
    if (c.handled_this_turn >= kLinesPerTurn) {
      c.lines_bytes += line.size();
      c.lines.push_back(line);
      return;
    }
    ++c.handled_this_turn;
    if (options_.delay_ms > 0 && !isEmergencyStop(line)) {  // the fault slows commands, never the stop
      c.pending = Client::Pending::kDelay;
      c.due = Clock::now() + std::chrono::milliseconds(options_.delay_ms);
      c.delayed_line = line;
      return;
    }
    handleLine(c, line);
  }

  void handleLine(Client& c, const std::string& line) {
    json id = nullptr;
    try {
      if (nestedDeeperThan(line, kMaxDepth)) {
        throw ControllerError(-32600, "invalid request: nesting deeper than " + std::to_string(kMaxDepth));
      }
      const json request = json::parse(line);
      if (!request.is_object() || !request.contains("jsonrpc") || request["jsonrpc"] != "2.0" ||
          !request.contains("method") || !request["method"].is_string()) {
        id = request.is_object() && request.contains("id") ? request["id"] : json(nullptr);
        throw ControllerError(-32600, "invalid request: expected {\"jsonrpc\": \"2.0\", \"method\": ..., \"id\": ...}");
      }
      id = request.value("id", json(nullptr));
      if (auto r = handle(c, request, id)) send(c, result(id, *r));
    } catch (const json::parse_error& e) {
      send(c, errorResponse(nullptr, -32700, std::string("parse error: ") + e.what()));
    } catch (const json::exception& e) {
      send(c, errorResponse(id, kInvalidParams, std::string("invalid params: ") + e.what()));
    } catch (const ControllerError& e) {
      send(c, errorResponse(id, e.code(), e.what()));
    } catch (const std::exception& e) {
      send(c, errorResponse(id, -32603, std::string("internal error: ") + e.what()));
    }
  }

  const geometry::JointGroup& group(const json& params, const char* key) const {
    return groupNamed(params.at(key), key);
  }
  const geometry::JointGroup& groupNamed(const json& name, const std::string& key) const {
    if (!name.is_string()) invalid("'" + key + "' must be a joint group's name");
    if (const auto* g = model_.robot().findGroup(name.get<std::string>())) return *g;
    invalid("unknown joint group '" + name.get<std::string>() + "'");
  }

  json jointState(const sim::JointState& s) const {
    return {{"names", names_},
            {"angles", std::vector<double>(s.q.data(), s.q.data() + s.q.size())},
            {"time", s.time},
            {"servo", s.servo},
            {"alarm", s.alarm}};
  }

  json objectPose() const {
    const std::optional<sim::ObjectState> o = model_.objectState();
    if (!o)
      throw ControllerError(ControllerError::kUnsupported, "no object is followed (start hironx-sim with --plan)");
    const Eigen::Matrix3d R = o->pose.linear();
    return {{"name", o->name},
            {"position", {o->pose.translation().x(), o->pose.translation().y(), o->pose.translation().z()}},
            {"rotation", {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)}},
            {"held_by", o->held_by},
            {"resting_on", o->resting_on.empty() ? json(nullptr) : json(o->resting_on)}};
  }

  // The answer, or nothing when it comes later (a wait, a check) or never (the connection goes).
  std::optional<json> handle(Client& c, const json& request, const json& id) {
    const std::string method = request["method"].get<std::string>();
    const json params = request.value("params", json::object());
    if (!params.is_object()) invalid("params must be an object");
    if (method == "getJointAngles") return jointState(model_.state());
    if (method == "emergencyStop") {
      log_.write("emergencyStop", "", c.id, model_.emergencyStop());
      return true;
    }
    if (c.over_limit) {
      throw ControllerError(ControllerError::kBusy,
                            "too many clients (" + std::to_string(options_.max_clients) +
                                "): this connection serves only emergencyStop and getJointAngles");
    }
    if (method == "getObjectPose") return objectPose();
    if (method == "isEmpty") return model_.idle(nullptr);
    if (method == "subscribe") {
      c.period = number(params, "period", 0.005, 10.0, 0.05);
      return true;
    }
    if (method == "acquireControl") {
      const double watchdog = number(params, "watchdog_s", 0.05, 60.0, 0.0);
      model_.take(c.id);
      c.watchdog_s = watchdog;
      return true;
    }
    if (method == "releaseControl") {
      model_.release(c.id);
      c.watchdog_s = 0.0;
      return true;
    }
    if (method == "waitInterpolationOfGroup") {
      const auto& g = group(params, "group");
      if (model_.idle(&g)) return true;
      c.pending = Client::Pending::kWait, c.pending_id = id, c.wait_for = &g;
      return std::nullopt;
    }
    static const std::set<std::string> kCommands{"servoOn",
                                                 "servoOff",
                                                 "clearOfGroup",
                                                 "setJointAnglesOfGroup",
                                                 "setJointAnglesSequenceOfGroup",
                                                 "setJointAnglesSequenceOfGroups",
                                                 "setHandWidth",
                                                 "goInitial",
                                                 "goOffPose"};
    if (!kCommands.count(method)) throw ControllerError(-32601, "unknown method '" + method + "'");
    // Everything below commands the robot: only the client in control.
    model_.take(c.id);
    if (method == "servoOn") return model_.servoOn(), true;
    if (method == "servoOff") return model_.servoOff(), true;
    if (method == "clearOfGroup") {
      const auto& g = group(params, "group");
      number(params, "tm", 0.0, kMaxTm, 0.0);  // the stop is at once; a given tm is checked all the same
      log_.write("clearOfGroup", g.name, c.id, model_.stop(&g));
      return true;
    }
    std::vector<sim::GroupMotion> motion = motionOf(method, params);
    ++c.motion_commands;
    ++motion_commands_;
    if (options_.drop_after >= 0 && c.motion_commands > options_.drop_after) {
      drop(c, "the --drop-after fault after " + std::to_string(options_.drop_after) + " motion commands");
      return std::nullopt;
    }
    if (options_.alarm_after >= 0 && !alarm_raised_ && motion_commands_ > options_.alarm_after) {
      alarm_raised_ = true;  // once: servoOn clears it and the robot is usable again
      log_.write("alarm", "the --alarm-after fault", c.id, model_.raiseAlarm());
    }
    checker_.submit({c.id, id, std::move(motion)});
    c.pending = Client::Pending::kCheck, c.pending_id = id;
    return std::nullopt;
  }

  // A motion command's parts, its numbers range-checked; limits and collisions are the checker's.
  std::vector<sim::GroupMotion> motionOf(const std::string& method, const json& params) const {
    if (method == "setJointAnglesOfGroup") {
      return {{&group(params, "group"), {vector(params.at("angles"))}, {duration(params.at("tm"))}}};
    }
    if (method == "setJointAnglesSequenceOfGroup") {
      sim::GroupMotion m{&group(params, "group"), {}, {}};
      if (!params.at("angles").is_array() || !params.at("tms").is_array()) invalid("'angles' and 'tms' must be arrays");
      for (const auto& a : params["angles"]) m.angles.push_back(vector(a));
      for (const auto& t : params["tms"]) m.tms.push_back(duration(t));
      return {m};
    }
    if (method == "setJointAnglesSequenceOfGroups") {
      // Several groups under one list of durations, checked whole and queued together.
      if (!params.at("groups").is_array() || !params.at("angles").is_array() || !params.at("tms").is_array())
        invalid("'groups', 'angles' and 'tms' must be arrays");
      if (params["groups"].empty() || params["groups"].size() != params["angles"].size())
        invalid("'angles' needs one list of points per group of 'groups'");
      std::vector<double> tms;
      for (const auto& t : params["tms"]) tms.push_back(duration(t));
      std::vector<sim::GroupMotion> motion;
      for (std::size_t g = 0; g < params["groups"].size(); ++g) {
        sim::GroupMotion m{&groupNamed(params["groups"][g], "groups"), {}, tms};
        if (std::any_of(motion.begin(), motion.end(), [&](const auto& o) { return o.group == m.group; }))
          invalid("group '" + m.group->name + "' named twice");
        if (!params["angles"][g].is_array()) invalid("'angles' must hold a list of points per group");
        for (const auto& a : params["angles"][g]) m.angles.push_back(vector(a));
        motion.push_back(std::move(m));
      }
      return motion;
    }
    if (method == "setHandWidth") {
      const auto& g = group(params, "hand");
      const auto& robot = model_.robot();
      // Each finger opens half the width, within its joint's limits.
      const int finger = g.variables.front();
      const double width =
          number(params, "width", 2.0 * robot.lowerLimits()[finger], 2.0 * robot.upperLimits()[finger]);
      return {{&g,
               {Eigen::VectorXd::Constant(static_cast<Eigen::Index>(g.variables.size()), 0.5 * width)},
               {duration(params.at("tm"))}}};
    }
    // goInitial, goOffPose: every body group to the named pose, together.
    const Eigen::VectorXd target = model_.robot().namedPose(method == "goInitial" ? "initial" : "off");
    const double tm = number(params, "tm", 1e-3, kMaxTm, 5.0);
    std::vector<sim::GroupMotion> motion;
    for (const char* name : {"torso", "head", "rarm", "larm"}) {
      if (const auto* g = model_.robot().findGroup(name))
        motion.push_back({g, {geometry::groupValues(*g, target)}, {tm}});
    }
    return motion;
  }

  // Answers what has become due: waits whose group is idle, delayed requests; then queued lines.
  void progress(Client& c, Clock::time_point now) {
    if (c.pending == Client::Pending::kWait && model_.idle(c.wait_for)) {
      c.pending = Client::Pending::kNone;
      send(c, result(c.pending_id, true));
    }
    if (c.pending == Client::Pending::kDelay && now >= c.due) {
      c.pending = Client::Pending::kNone;
      handleLine(c, std::exchange(c.delayed_line, {}));
    }
    while (c.pending == Client::Pending::kNone && !c.lines.empty() && c.close_cause.empty() &&
           c.handled_this_turn < kLinesPerTurn) {
      std::string line = std::move(c.lines.front());
      c.lines.pop_front();
      c.lines_bytes -= line.size();
      takeLine(c, line);
    }
  }

  void stream() {
    std::optional<sim::JointState> state;
    std::string line;
    for (auto& [id, c] : clients_) {
      if (c.period <= 0.0 || !c.close_cause.empty()) continue;
      if (!state) state = model_.state();
      if (state->time - c.last_streamed + 1e-9 < c.period) continue;
      if (line.empty()) line = dump(json{{"jsonrpc", "2.0"}, {"method", "jointState"}, {"params", jointState(*state)}});
      c.last_streamed = state->time;
      queue(c, line);
    }
  }

  void enforceLimits(Client& c, Clock::time_point now) {
    using seconds = std::chrono::duration<double>;
    if (c.out_bytes > kMaxUnsent || (!c.out.empty() && now - c.out.front().queued > kMaxBehind)) {
      return drop(c, "not reading: " + std::to_string(c.out_bytes) + " bytes unsent, the oldest for " +
                         std::to_string(seconds(now - c.out.front().queued).count()) + " s");
    }
    if (c.over_limit && now - c.connected > kOverLimitGrace) return drop(c, "over the client limit");
    if (c.watchdog_s > 0.0 && seconds(now - c.last_request).count() > c.watchdog_s && model_.release(c.id)) {
      log_.write("watchdog", "no request for " + std::to_string(c.watchdog_s) + " s", c.id, model_.stop(nullptr));
      c.watchdog_s = 0.0;
    }
    if (!c.over_limit && c.pending == Client::Pending::kNone && c.period <= 0.0 && c.lines.empty() &&
        seconds(now - c.last_request).count() > options_.idle_timeout_s && !model_.controls(c.id)) {
      drop(c, "idle for " + std::to_string(options_.idle_timeout_s) + " s");
    }
  }

  void send(Client& c, const json& message) { queue(c, dump(message)); }
  void queue(Client& c, const std::string& line) {
    if (!c.close_cause.empty()) return;
    c.out.push_back({line + "\n", Clock::now()});
    c.out_bytes += line.size() + 1;
  }

  void flush(Client& c) {
    while (!c.out.empty() && c.close_cause.empty()) {
      const std::string& bytes = c.out.front().bytes;
      const ssize_t n =
          ::send(c.fd, bytes.data() + c.out_offset, bytes.size() - c.out_offset, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) gone(c, std::strerror(errno));
        return;
      }
      c.out_offset += static_cast<std::size_t>(n);
      c.out_bytes -= static_cast<std::size_t>(n);
      if (c.out_offset < bytes.size()) return;
      c.out.pop_front();
      c.out_offset = 0;
    }
  }

  const SimulatorOptions& options_;
  sim::MotionModel& model_;
  StopLog& log_;
  Checker& checker_;
  int listener_, wake_fd_;
  json names_ = json::array();
  std::map<int, Client> clients_;
  int next_id_ = 1;
  int motion_commands_ = 0;
  bool alarm_raised_ = false;
};

}  // namespace

static void require(bool ok, const std::string& what) {
  if (!ok) throw geometry::InputError(what);
}

void sim::checkOptions(const SimulatorOptions& o) {
  require(o.port >= 0 && o.port <= 65535, "--port " + std::to_string(o.port) + ": must be in [0, 65535]");
  require(std::isfinite(o.time_scale) && o.time_scale >= 1e-3 && o.time_scale <= 1e4,
          "--time-scale: must be a finite number in [0.001, 10000]");
  require(o.drop_after >= -1, "--drop-after: must be -1 (off) or a count >= 0");
  require(o.alarm_after >= -1, "--alarm-after: must be -1 (off) or a count >= 0");
  require(o.delay_ms >= 0 && o.delay_ms <= 60000, "--delay-ms: must be in [0, 60000]");
  require(o.max_clients >= 1 && o.max_clients <= 1000, "--max-clients: must be in [1, 1000]");
  require(std::isfinite(o.idle_timeout_s) && o.idle_timeout_s >= 0.1 && o.idle_timeout_s <= 86400,
          "--idle-timeout: must be a finite number of seconds in [0.1, 86400]");
}

std::unique_ptr<sim::MotionModel> sim::motionModelFor(const SimulatorOptions& options) {
  auto robot = geometry::loadRobot(options.robot);
  std::vector<geometry::EnvironmentObject> environment;
  std::vector<geometry::SupportSurface> supports;
  try {
    if (!options.scene.empty()) {
      const geometry::Scene scene = geometry::readScene(options.scene);
      environment = geometry::environmentOf(scene);
      supports = scene.support_surfaces;
    }
  } catch (const std::exception& e) {  // a scene that cannot be used is the user's to fix, whatever failed
    throw geometry::InputError("--scene " + options.scene + ": " + e.what());
  }
  if (!options.plan.empty()) {
    try {
      const planning::Plan plan = planning::readPlan(options.plan, *robot);
      if (!plan.object) throw geometry::InputError("the plan names no object");
      return std::make_unique<sim::MotionModel>(robot, std::move(environment), &*plan.object, std::move(supports));
    } catch (const std::exception& e) {
      throw geometry::InputError("--plan " + options.plan + ": " + e.what());
    }
  }
  return std::make_unique<sim::MotionModel>(robot, std::move(environment));
}

void sim::interpolate(MotionModel& model, double time_scale, const std::atomic<bool>& stop,
                      const std::function<void(const MotionEvents&)>& on_events) {
  // Real time drives the motion: each step advances by the time that really passed, so a late
  // wake-up does not slow the robot down.
  auto last = Clock::now();
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::duration<double>(kTickSeconds));
    const auto now = Clock::now();
    const MotionEvents events =
        model.tick(std::min(std::chrono::duration<double>(now - last).count(), 0.1) * time_scale);
    if (!events.holds.empty() || events.fault) on_events(events);
    last = now;
  }
}

int runSimulator(const SimulatorOptions& options) {
  sim::checkOptions(options);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(options.port));
  require(::inet_pton(AF_INET, options.host.c_str(), &address.sin_addr) == 1,
          "--host '" + options.host + "': not an IPv4 address");
  const auto model_owned = sim::motionModelFor(options);
  sim::MotionModel& model = *model_owned;
  StopLog log(options.record);

  int wake[2];
  if (::pipe2(wake, O_NONBLOCK | O_CLOEXEC) != 0) throw std::runtime_error("cannot make the wake pipe");
  wake_write_fd = wake[1];
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);
  const int listener = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int yes = 1;
  ::setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || ::listen(listener, 64) != 0) {
    std::cerr << "hironx-sim: cannot listen on " << options.host << ":" << options.port << ": " << std::strerror(errno)
              << "\n";
    return 2;
  }
  socklen_t length = sizeof address;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
  std::cout << "hironx-sim listening on " << options.host << ":" << ntohs(address.sin_port) << std::endl;

  std::thread interpolator([&] {
    sim::interpolate(model, options.time_scale, stop_requested, [&](const sim::MotionEvents& e) {
      for (const std::string& hold : e.holds) std::cerr << "hironx-sim: " << hold << "\n";
      if (e.fault) log.write(e.cause, *e.fault, 0, e.stop);
    });
  });
  {
    Checker checker(model);
    Server server(options, model, log, checker, listener, wake[0]);
    server.run();
  }
  interpolator.join();
  ::close(listener);
  ::close(wake[0]);
  return 0;
}

}  // namespace cellplan::execution

#include "execution/simulator.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "execution/command_check.h"
#include "execution/controller.h"
#include "geometry/collision_world.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"

namespace cellplan::execution {
namespace {

using nlohmann::json;
constexpr std::size_t kMaxLine = 1 << 20;  // bytes of one request line
constexpr double kTickSeconds = 0.005;     // real time between interpolation steps

std::atomic<bool> stop_requested{false};
void onSignal(int) { stop_requested = true; }

// One connected client: its socket and whether it wants joint states.
struct Connection {
  int fd = -1;
  int id = 0;
  std::mutex write_mutex;
  std::atomic<bool> open{true};
  std::atomic<double> stream_period{0.0};  // s; 0: not subscribed
  double since_stream = 0.0;
  int motion_commands = 0;
  bool send(const std::string& line) {
    std::lock_guard lock(write_mutex);
    const std::string data = line + "\n";
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return open = false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
};

// Hoff-Arbib between rest points, as the real controller interpolates.
double minimumJerk(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

struct Segment {
  Eigen::VectorXd target;
  double duration;
};

class Simulator {
 public:
  explicit Simulator(const SimulatorOptions& options)
      : options_(options), robot_(geometry::loadRobot(options.robot)), q_(robot_->defaultConfiguration()) {
    if (!options.scene.empty()) {
      scene_ = geometry::readScene(options.scene);
      world_.emplace(robot_, geometry::environmentOf(*scene_));
      collision_data_ = std::make_unique<geometry::CollisionData>(*world_);
    }
    for (const auto& g : robot_->groups()) groups_[g.name];
  }

  // Advances every group's motion by dt simulated seconds.
  void tick(double dt) {
    std::lock_guard lock(mutex_);
    for (auto& [name, state] : groups_) {
      const auto& g = robot_->groupNamed(name);
      double left = dt;
      while (left > 0 && !state.queue.empty()) {
        Segment& s = state.queue.front();
        if (state.elapsed == 0.0) state.from = geometry::groupValues(g, q_);
        const double step = std::min(left, s.duration - state.elapsed);
        state.elapsed += step;
        left -= step;
        const double a = minimumJerk(std::clamp(state.elapsed / s.duration, 0.0, 1.0));
        geometry::setGroupValues(g, state.from + a * (s.target - state.from), q_);
        if (state.elapsed >= s.duration - 1e-12) state.queue.pop_front(), state.elapsed = 0.0;
      }
    }
    sim_time_ += dt;
    moved_.notify_all();
  }

  json handle(const json& request, Connection& c) {
    const std::string method = request.at("method").get<std::string>();
    const json params = request.value("params", json::object());
    if (method == "getJointAngles") return jointState();
    if (method == "isEmpty") return isEmpty();
    if (method == "subscribe") {
      c.stream_period = params.value("period", 0.05);
      return true;
    }
    if (method == "acquireControl") return take(c), true;
    if (method == "releaseControl") {
      std::lock_guard lock(mutex_);
      if (controller_ == c.id) controller_ = 0;
      return true;
    }
    if (method == "waitInterpolationOfGroup") return wait(group(params.at("group").get<std::string>())), true;
    if (method == "emergencyStop") {
      std::lock_guard lock(mutex_);
      for (auto& [name, s] : groups_) s.queue.clear(), s.elapsed = 0.0;
      servo_ = false;
      return true;
    }
    // Everything below commands the robot: only the client in control.
    take(c);
    if (method == "servoOn") {
      std::lock_guard lock(mutex_);
      servo_ = true, alarm_ = false;
      return true;
    }
    if (method == "servoOff") {
      std::lock_guard lock(mutex_);
      servo_ = false;
      return true;
    }
    if (method == "clearOfGroup") {
      std::lock_guard lock(mutex_);
      auto& s = groups_.at(group(params.at("group").get<std::string>()).name);
      s.queue.clear(), s.elapsed = 0.0;
      return true;
    }
    ++c.motion_commands;
    ++motion_commands_;
    if (options_.alarm_after >= 0 && motion_commands_ > options_.alarm_after) {
      std::lock_guard lock(mutex_);
      alarm_ = true;
    }
    if (method == "setJointAnglesOfGroup") {
      const auto& g = group(params.at("group").get<std::string>());
      return command(g, {vector(params.at("angles"))}, {params.at("tm").get<double>()}), true;
    }
    if (method == "setJointAnglesSequenceOfGroup") {
      const auto& g = group(params.at("group").get<std::string>());
      std::vector<Eigen::VectorXd> angles;
      for (const auto& a : params.at("angles")) angles.push_back(vector(a));
      return command(g, angles, params.at("tms").get<std::vector<double>>()), true;
    }
    if (method == "setHandWidth") {
      const auto& g = group(params.at("hand").get<std::string>());
      const double width = params.at("width").get<double>();
      return command(g, {Eigen::VectorXd::Constant(static_cast<Eigen::Index>(g.variables.size()), 0.5 * width)},
                     {params.at("tm").get<double>()}),
             true;
    }
    if (method == "goInitial" || method == "goOffPose") {
      const Eigen::VectorXd target = robot_->namedPose(method == "goInitial" ? "initial" : "off");
      const double tm = params.value("tm", 5.0);
      for (const char* name : {"torso", "head", "rarm", "larm"}) {
        const auto& g = robot_->groupNamed(name);
        command(g, {geometry::groupValues(g, target)}, {tm});
      }
      return true;
    }
    throw ControllerError(-32601, "unknown method '" + method + "'");
  }

  json jointState() {
    std::lock_guard lock(mutex_);
    json names = json::array();
    for (int v = 0; v < robot_->variableCount(); ++v) names.push_back(robot_->variableName(v));
    return {{"names", names}, {"angles", std::vector<double>(q_.data(), q_.data() + q_.size())}, {"time", sim_time_},
            {"servo", servo_}, {"alarm", alarm_}};
  }

  void release(const Connection& c) {
    std::lock_guard lock(mutex_);
    if (controller_ == c.id) controller_ = 0;
  }

  const SimulatorOptions& options() const { return options_; }

 private:
  struct GroupState {
    std::deque<Segment> queue;
    double elapsed = 0.0;
    Eigen::VectorXd from;
  };

  static Eigen::VectorXd vector(const json& j) {
    const auto v = j.get<std::vector<double>>();
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }

  const geometry::JointGroup& group(const std::string& name) const {
    if (const auto* g = robot_->findGroup(name)) return *g;
    throw ControllerError(kInvalidParams, "unknown joint group '" + name + "'");
  }


  bool isEmpty() {
    std::lock_guard lock(mutex_);
    for (const auto& [name, s] : groups_) {
      if (!s.queue.empty()) return false;
    }
    return true;
  }

  void take(const Connection& c) {
    std::lock_guard lock(mutex_);
    if (controller_ != 0 && controller_ != c.id) {
      throw ControllerError(ControllerError::kBusy, "another client holds control of the robot");
    }
    controller_ = c.id;
  }

  void wait(const geometry::JointGroup& g) {
    std::unique_lock lock(mutex_);
    moved_.wait(lock, [&] { return groups_.at(g.name).queue.empty() || stop_requested; });
  }

  // Validates the whole command, then queues it: nothing moves when any part is refused.
  void command(const geometry::JointGroup& g, const std::vector<Eigen::VectorXd>& angles, const std::vector<double>& tms) {
    std::lock_guard lock(mutex_);
    if (alarm_) throw ControllerError(ControllerError::kServoAlarm, "servo alarm: call servoOn to reset");
    if (!servo_) throw ControllerError(ControllerError::kServoOff, "servo is off");
    if (angles.empty() || angles.size() != tms.size()) throw ControllerError(kInvalidParams, "angles and tms differ in count or are empty");
    auto& state = groups_.at(g.name);
    // Where the group will be when this command starts: the end of what is queued.
    Eigen::VectorXd from = state.queue.empty() ? geometry::groupValues(g, q_) : state.queue.back().target;
    Eigen::VectorXd q_check = q_;
    for (const auto& [name, other] : groups_) {
      if (!other.queue.empty()) geometry::setGroupValues(robot_->groupNamed(name), other.queue.back().target, q_check);
    }
    for (std::size_t k = 0; k < angles.size(); ++k) {
      const Eigen::VectorXd& a = angles[k];
      checkGroupPoint(*robot_, g, from, a, tms[k], k);
      if (world_) checkMotion(g, from, a, q_check);
      from = a;
    }
    for (std::size_t k = 0; k < angles.size(); ++k) state.queue.push_back({angles[k], tms[k]});
  }

  // The straight joint-space motion of group g from a to b, the other joints at q, sampled.
  void checkMotion(const geometry::JointGroup& g, const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::VectorXd& q) {
    const int samples = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.02)));
    for (int s = 1; s <= samples; ++s) {
      const Eigen::VectorXd x = a + (b - a) * (double(s) / samples);
      geometry::setGroupValues(g, x, q);
      const auto r = geometry::checkCollision(*world_, *collision_data_, q);
      if (r.collision) {
        throw ControllerError(ControllerError::kCollision, "the motion of " + g.name + " collides: " + r.pairs.front().body_a +
                                                        " <-> " + r.pairs.front().body_b);
      }
    }
  }

  SimulatorOptions options_;
  std::shared_ptr<const geometry::RobotModel> robot_;
  std::optional<geometry::Scene> scene_;
  std::optional<geometry::CollisionWorld> world_;
  std::unique_ptr<geometry::CollisionData> collision_data_;
  std::mutex mutex_;
  std::condition_variable moved_;
  Eigen::VectorXd q_;
  std::map<std::string, GroupState> groups_;
  bool servo_ = true, alarm_ = false;
  int controller_ = 0;  // connection id in control; 0: none
  int motion_commands_ = 0;
  double sim_time_ = 0.0;
};

// Requests can carry any bytes, and error messages quote them: never let invalid UTF-8 throw.
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json errorResponse(const json& id, int code, const std::string& message) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}};
}

// Reads requests line by line and answers each; returns when the client goes or must be dropped.
void serve(Simulator& sim, Connection& c) {
  std::string buffer;
  bool discarding = false;  // inside an oversized line: skip to its end
  char chunk[65536];
  while (c.open && !stop_requested) {
    pollfd p{c.fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
    if (n <= 0) break;
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      std::string line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      if (discarding) {
        discarding = false;
        continue;
      }
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      if (sim.options().delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sim.options().delay_ms));
      json id = nullptr;
      json response;
      try {
        const json request = json::parse(line);
        if (!request.is_object() || request.value("jsonrpc", "") != "2.0" || !request.contains("method") ||
            !request["method"].is_string()) {
          response = errorResponse(request.is_object() && request.contains("id") ? request["id"] : json(nullptr), -32600,
                                   "invalid request: expected {\"jsonrpc\": \"2.0\", \"method\": ..., \"id\": ...}");
        } else {
          id = request.value("id", json(nullptr));
          const json result = sim.handle(request, c);
          response = {{"jsonrpc", "2.0"}, {"id", id}, {"result", result}};
        }
      } catch (const json::parse_error& e) {
        response = errorResponse(nullptr, -32700, std::string("parse error: ") + e.what());
      } catch (const json::exception& e) {
        response = errorResponse(id, kInvalidParams, std::string("invalid params: ") + e.what());
      } catch (const ControllerError& e) {
        response = errorResponse(id, e.code(), e.what());
      } catch (const std::exception& e) {
        response = errorResponse(id, -32603, std::string("internal error: ") + e.what());
      }
      if (sim.options().drop_after >= 0 && c.motion_commands > sim.options().drop_after) {
        c.open = false;  // the injected fault: the connection goes without an answer
        break;
      }
      if (!c.send(dump(response))) break;
    }
    if (buffer.size() > kMaxLine) {
      buffer.clear();
      discarding = true;
      c.send(dump(errorResponse(nullptr, -32600, "request longer than 1 MiB")));
    }
  }
  sim.release(c);
  ::shutdown(c.fd, SHUT_RDWR);
  ::close(c.fd);
  c.open = false;
}

}  // namespace

int runSimulator(const SimulatorOptions& options) {
  Simulator sim(options);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  const int yes = 1;
  ::setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(options.port));
  if (::inet_pton(AF_INET, options.host.c_str(), &address.sin_addr) != 1) {
    std::cerr << "hironx-sim: bad host address '" << options.host << "'\n";
    return 2;
  }
  if (::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || ::listen(listener, 8) != 0) {
    std::cerr << "hironx-sim: cannot listen on " << options.host << ":" << options.port << ": " << std::strerror(errno) << "\n";
    return 2;
  }
  socklen_t length = sizeof address;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
  std::cout << "hironx-sim listening on " << options.host << ":" << ntohs(address.sin_port) << std::endl;

  std::mutex connections_mutex;
  std::vector<std::shared_ptr<Connection>> connections;
  std::vector<std::pair<std::shared_ptr<Connection>, std::thread>> threads;
  std::thread interpolator([&] {
    auto next = std::chrono::steady_clock::now();
    while (!stop_requested) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(kTickSeconds));
      std::this_thread::sleep_until(next);
      const double dt = kTickSeconds * options.time_scale;
      sim.tick(dt);
      std::lock_guard lock(connections_mutex);
      for (auto& c : connections) {
        const double period = c->stream_period;
        if (!c->open || period <= 0.0) continue;
        c->since_stream += dt;
        if (c->since_stream + 1e-9 < period) continue;
        c->since_stream = 0.0;
        c->send(dump(json{{"jsonrpc", "2.0"}, {"method", "jointState"}, {"params", sim.jointState()}}));
      }
    }
  });
  int next_id = 1;
  while (!stop_requested) {
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const int fd = ::accept(listener, nullptr, nullptr);
    if (fd < 0) continue;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    std::lock_guard lock(connections_mutex);
    connections.erase(std::remove_if(connections.begin(), connections.end(), [](const auto& c) { return !c->open; }),
                      connections.end());
    // Threads of clients that have gone are finished (or finishing): join them, keep the rest.
    for (auto it = threads.begin(); it != threads.end();) {
      if (it->first->open) {
        ++it;
      } else {
        it->second.join();
        it = threads.erase(it);
      }
    }
    if (connections.size() >= options.max_clients) {
      const std::string busy = dump(errorResponse(nullptr, ControllerError::kBusy, "too many clients")) + "\n";
      ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    auto c = std::make_shared<Connection>();
    c->fd = fd;
    c->id = next_id++;
    connections.push_back(c);
    threads.emplace_back(c, std::thread([&sim, c] { serve(sim, *c); }));
  }
  ::close(listener);
  interpolator.join();
  for (auto& [c, t] : threads) t.join();
  return 0;
}

}  // namespace cellplan::execution

#include "execution/simulator_client.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "execution/simulator.h"

namespace cellplan::execution {

using nlohmann::json;

struct SimulatorClient::Impl {
  Impl(const geometry::RobotModel& r, std::string a, double t) : robot(r), address(std::move(a)), timeout_s(t) {}
  const geometry::RobotModel& robot;
  std::string address;
  double timeout_s;
  int fd = -1;
  std::string buffer;
  long next_id = 1;

  [[noreturn]] void lost(const std::string& what) {
    if (fd >= 0) ::close(fd), fd = -1;
    throw ControllerError(ControllerError::kConnection, "controller " + address + ": " + what);
  }

  std::string readLine() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char chunk[65536];
    for (;;) {
      const auto nl = buffer.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer.substr(0, nl);
        buffer.erase(0, nl + 1);
        return line;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) lost("no answer within " + std::to_string(timeout_s) + " s");
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) lost("connection lost");
      buffer.append(chunk, static_cast<std::size_t>(n));
    }
  }

  json call(const std::string& method, const json& params) {
    if (fd < 0) lost("not connected");
    const long id = next_id++;
    const std::string line = json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump() + "\n";
    for (std::size_t sent = 0; sent < line.size();) {
      const ssize_t n = ::send(fd, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) lost("connection lost");
      sent += static_cast<std::size_t>(n);
    }
    for (;;) {
      const json response = json::parse(readLine(), nullptr, false);
      if (response.is_discarded()) lost("answer is not JSON");
      if (response.contains("method")) continue;  // a notification (joint states), not our answer
      // An error with no id answers a request the controller could not read (too long, not
      // JSON): ours, as no other is under way. Waiting on would hang until the connection drops.
      if (response.contains("error") && response.value("id", json()).is_null()) {
        throw ControllerError(
            response["error"].value("code", -32600),
            "the controller could not read the " + method + " request: " + response["error"].value("message", "error"));
      }
      if (response.value("id", json()) != json(id)) continue;
      if (response.contains("error")) {
        throw ControllerError(response["error"].value("code", -32603), response["error"].value("message", "error"));
      }
      return response.value("result", json());
    }
  }

  json groupAngles(const Eigen::VectorXd& a) { return std::vector<double>(a.data(), a.data() + a.size()); }

  // A sequence of points (per group), sent as one request when it fits in one (kMaxRequestBytes),
  // else as consecutive requests of fewer points each: the controller queues each after the last,
  // so the motion is the same. A single point that does not fit is refused before it is sent.
  void sequence(const std::string& method, json params, const std::vector<std::vector<Eigen::VectorXd>>& angles,
                const std::vector<double>& tms, bool several_groups) {
    json per_group = json::array();
    for (const auto& group : angles) {
      json points = json::array();
      for (const auto& a : group) points.push_back(groupAngles(a));
      per_group.push_back(points);
    }
    params["angles"] = several_groups ? per_group : per_group.front();
    params["tms"] = tms;
    const std::size_t bytes =
        json{{"jsonrpc", "2.0"}, {"id", next_id}, {"method", method}, {"params", params}}.dump().size() + 1;
    if (bytes <= kMaxRequestBytes) {
      call(method, params);
      return;
    }
    if (tms.size() < 2) {
      throw ControllerError(ControllerError::kUnsupported, method + ": one point is " + std::to_string(bytes) +
                                                               " bytes, more than a request may be (" +
                                                               std::to_string(kMaxRequestBytes) + ")");
    }
    const std::size_t half = tms.size() / 2;
    for (const auto& [from, to] : {std::pair<std::size_t, std::size_t>{0, half}, {half, tms.size()}}) {
      std::vector<std::vector<Eigen::VectorXd>> part;
      for (const auto& group : angles) part.emplace_back(group.begin() + from, group.begin() + to);
      json rest = params;
      rest.erase("angles");
      rest.erase("tms");
      sequence(method, rest, part, std::vector<double>(tms.begin() + from, tms.begin() + to), several_groups);
    }
  }
};

SimulatorClient::SimulatorClient(const geometry::RobotModel& robot, const std::string& address, double timeout_s)
    : impl_(std::make_unique<Impl>(robot, address, timeout_s)) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos)
    throw ControllerError(ControllerError::kConnection, "controller address '" + address + "': expected HOST:PORT");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(address.substr(0, colon).c_str(), address.substr(colon + 1).c_str(), &hints, &found) != 0 ||
      !found) {
    throw ControllerError(ControllerError::kConnection, "controller address '" + address + "' cannot be resolved");
  }
  const int fd = ::socket(found->ai_family, found->ai_socktype, found->ai_protocol);
  const bool ok = fd >= 0 && ::connect(fd, found->ai_addr, found->ai_addrlen) == 0;
  ::freeaddrinfo(found);
  if (!ok) {
    if (fd >= 0) ::close(fd);
    throw ControllerError(ControllerError::kConnection, "no controller at " + address + " (is hironx-sim running?)");
  }
  const int yes = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  impl_->fd = fd;
}

SimulatorClient::~SimulatorClient() {
  if (impl_->fd >= 0) ::close(impl_->fd);
}

std::string SimulatorClient::call(const std::string& method, const std::string& params_json) {
  return impl_->call(method, json::parse(params_json)).dump();
}

void SimulatorClient::setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) {
  impl_->call("setJointAnglesOfGroup", {{"group", group}, {"angles", impl_->groupAngles(angles)}, {"tm", tm}});
}

void SimulatorClient::setJointAnglesSequenceOfGroup(const std::string& group,
                                                    const std::vector<Eigen::VectorXd>& angles,
                                                    const std::vector<double>& tms) {
  impl_->sequence("setJointAnglesSequenceOfGroup", {{"group", group}}, {angles}, tms, false);
}

void SimulatorClient::setJointAnglesSequenceOfGroups(const std::vector<std::string>& groups,
                                                     const std::vector<std::vector<Eigen::VectorXd>>& angles,
                                                     const std::vector<double>& tms) {
  impl_->sequence("setJointAnglesSequenceOfGroups", {{"groups", groups}}, angles, tms, true);
}

void SimulatorClient::waitInterpolationOfGroup(const std::string& group) {
  impl_->call("waitInterpolationOfGroup", {{"group", group}});
}
void SimulatorClient::clearOfGroup(const std::string& group, double tm) {
  impl_->call("clearOfGroup", {{"group", group}, {"tm", tm}});
}
void SimulatorClient::setHandWidth(const std::string& hand, double width, double tm) {
  impl_->call("setHandWidth", {{"hand", hand}, {"width", width}, {"tm", tm}});
}
void SimulatorClient::servoOn() { impl_->call("servoOn", json::object()); }
void SimulatorClient::servoOff() { impl_->call("servoOff", json::object()); }
void SimulatorClient::goInitial(double tm) { impl_->call("goInitial", {{"tm", tm}}); }
void SimulatorClient::goOffPose(double tm) { impl_->call("goOffPose", {{"tm", tm}}); }
namespace {

// An answer of the wrong shape is the controller's fault, said as such (never a crash).
template <typename T>
T read(const json& answer, const char* what, T (*convert)(const json&)) {
  try {
    return convert(answer);
  } catch (const json::exception& e) {
    throw ControllerError(-32603, std::string("the controller's answer to ") + what + " is malformed: " + e.what());
  }
}

}  // namespace

bool SimulatorClient::isEmpty() {
  return read<bool>(impl_->call("isEmpty", json::object()), "isEmpty", [](const json& j) { return j.get<bool>(); });
}

ControllerStatus SimulatorClient::status() {
  return read<ControllerStatus>(impl_->call("getJointAngles", json::object()), "getJointAngles", [](const json& j) {
    return ControllerStatus{j.at("servo").get<bool>(), j.at("alarm").get<bool>()};
  });
}

Eigen::VectorXd SimulatorClient::jointAngles() {
  const auto angles =
      read<std::vector<double>>(impl_->call("getJointAngles", json::object()), "getJointAngles",
                                [](const json& j) { return j.at("angles").get<std::vector<double>>(); });
  if (static_cast<int>(angles.size()) != impl_->robot.variableCount()) {
    throw ControllerError(-32603, "the controller reports " + std::to_string(angles.size()) +
                                      " joints, the robot has " + std::to_string(impl_->robot.variableCount()));
  }
  return Eigen::Map<const Eigen::VectorXd>(angles.data(), static_cast<Eigen::Index>(angles.size()));
}

std::optional<ObservedObject> SimulatorClient::observedObject() {
  json answer;
  try {
    answer = impl_->call("getObjectPose", json::object());
  } catch (const ControllerError& e) {
    if (e.code() == ControllerError::kUnsupported) return std::nullopt;
    throw;
  }
  return read<ObservedObject>(answer, "getObjectPose", [](const json& j) {
    ObservedObject o;
    o.name = j.at("name").get<std::string>();
    const auto p = j.at("position").get<std::vector<double>>();
    const auto r = j.at("rotation").get<std::vector<double>>();
    if (p.size() != 3 || r.size() != 9) throw json::other_error::create(501, "position 3, rotation 9 numbers", &j);
    o.pose.translation() << p[0], p[1], p[2];
    o.pose.linear() << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    const Eigen::Matrix3d R = o.pose.linear();
    if (!o.pose.matrix().allFinite() || !(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0)
      throw json::other_error::create(501, "the rotation is not a rotation matrix", &j);
    o.held_by = j.at("held_by").get<std::vector<std::string>>();
    if (!j.at("resting_on").is_null()) o.resting_on = j.at("resting_on").get<std::string>();
    o.observer = "hironx-sim";
    return o;
  });
}

}  // namespace cellplan::execution

// The ROS controller: actionlib clients per joint group, /joint_states, the hand services.
// Threads: the caller's (commands, waits, stops), and two spinner threads on a callback queue of
// this controller's own (joint states, the action clients' status and results). A stop is a
// cancel message published from the caller's thread on a publisher of its own: it waits on no
// callback, no lock of actionlib's and no earlier command.

#include "execution/ros_controller.h"

#include <actionlib/client/action_client.h>
#include <actionlib_msgs/GoalID.h>
#include <cellplan_msgs/SetHandWidth.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "execution/command_check.h"
#include "ros_wire.h"

namespace cellplan::execution {
namespace {

using Action = control_msgs::FollowJointTrajectoryAction;
using Client = actionlib::ActionClient<Action>;
using Clock = std::chrono::steady_clock;

constexpr double kWaitMargin = 10.0;     // s a goal may take beyond its trajectory's duration
constexpr double kHandTolerance = 1e-4;  // m a finger may be from its commanded opening, reached
// A sanitizer build (scripts/sanitize.sh) runs hironx-sim --ros several times slower, its joint
// states further apart: their age limit is scaled by as much, as the planner's wall-clock caps are.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr double kStaleScale = 10.0;
#else
constexpr double kStaleScale = 1.0;
#endif

[[noreturn]] void lost(const std::string& what) { throw ControllerError(ControllerError::kConnection, what); }

}  // namespace

struct RosController::Impl {
  struct Group {
    const geometry::JointGroup* group = nullptr;
    std::string action;
    std::unique_ptr<Client> client;
    ros::Publisher cancel;  // the stop's own publisher on <action>/cancel
    std::optional<Client::GoalHandle> goal;
    double duration = 0.0;
  };
  struct Hand {
    const geometry::JointGroup* group = nullptr;
    std::string service;
    std::optional<double> target;  // the opening commanded, until seen reached
    Clock::time_point deadline;
  };

  Impl(const geometry::RobotModel& r, RosControllerOptions o) : robot(r), options(std::move(o)) {}

  const geometry::RobotModel& robot;
  RosControllerOptions options;
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> node, stop_node;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber joint_states;
  std::map<std::string, Group> groups;
  std::map<std::string, Hand> hands;

  std::mutex state_mutex;  // guards the observed state below (written by the spinner)
  Eigen::VectorXd q;
  std::vector<bool> seen;
  std::optional<Clock::time_point> last_state;
  std::string state_error;

  void onJointState(const sensor_msgs::JointState& m) {
    std::lock_guard lock(state_mutex);
    try {
      ros1::readJointState(robot, m, q, seen);
      last_state = Clock::now();
      state_error.clear();
    } catch (const ControllerError& e) {
      state_error = e.what();
    }
  }

  // The robot's configuration as last observed, or ControllerError saying why it is not known.
  Eigen::VectorXd observed() {
    std::lock_guard lock(state_mutex);
    if (!state_error.empty()) lost("the last " + options.joint_states + " message was malformed: " + state_error);
    if (!last_state)
      lost("no " + options.joint_states + " message received yet: the robot's joint angles are not known");
    const double age = std::chrono::duration<double>(Clock::now() - *last_state).count();
    if (age > kStaleScale * options.stale_after_s)
      lost("no " + options.joint_states + " message for " + std::to_string(age) +
           " s: the robot's joint angles are not known");
    std::string missing;
    for (int v = 0; v < robot.variableCount(); ++v)
      if (!seen[static_cast<std::size_t>(v)]) missing += (missing.empty() ? "" : ", ") + robot.variableName(v);
    if (!missing.empty())
      lost(options.joint_states + " never gave " + missing + ": the robot's state is not fully known");
    return q;
  }

  // Seconds since the last joint state arrived (infinite before the first).
  double stateAge() {
    std::lock_guard lock(state_mutex);
    return last_state ? std::chrono::duration<double>(Clock::now() - *last_state).count()
                      : std::numeric_limits<double>::infinity();
  }

  Group& groupOf(const std::string& name) {
    const auto it = groups.find(name);
    if (it == groups.end())
      throw ControllerError(kInvalidParams, "no action server for the joint group '" + name + "'");
    return it->second;
  }

  void send(Group& g, const std::vector<Eigen::VectorXd>& angles, const std::vector<double>& tms) {
    if (!g.client->isServerConnected()) lost("the action server " + g.action + " went away");
    if (g.goal && g.goal->getCommState() != actionlib::CommState::DONE)
      throw ControllerError(ControllerError::kBusy, g.group->name + ": a goal is still running on " + g.action);
    control_msgs::FollowJointTrajectoryGoal goal;
    goal.trajectory = ros1::groupTrajectory(robot, *g.group, angles, tms);
    g.duration = 0.0;
    for (double t : tms) g.duration += t;
    g.goal = g.client->sendGoal(goal);
  }

  // Until the group's goal is done: its result, or ControllerError with the reason.
  void wait(Group& g) {
    if (!g.goal) return;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(g.duration + kWaitMargin));
    auto next_check = Clock::now();
    while (g.goal->getCommState() != actionlib::CommState::DONE) {
      const auto now = Clock::now();
      if (now > deadline)
        lost(g.action + ": no result " + std::to_string(kWaitMargin) + " s after the trajectory's end");
      if (const double age = stateAge(); age > kStaleScale * options.stale_after_s)
        lost("no " + options.joint_states + " message for " + std::to_string(age) + " s while " + g.group->name +
             " moves: the controller is not heard from (frozen?)");
      if (now >= next_check) {  // a lost server or master never answers: look every half second
        if (!g.client->isServerConnected()) lost("the action server " + g.action + " went away");
        if (!ros::master::check()) lost("the ROS master " + ros::master::getURI() + " went away");
        next_check = now + std::chrono::milliseconds(500);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const auto state = g.goal->getTerminalState();
    const auto result = g.goal->getResult();
    g.goal.reset();
    using S = actionlib::TerminalState;
    if (state == S::SUCCEEDED) return;
    const std::string what = g.group->name + "'s goal " + state.toString() + " by " + g.action;
    if (state == S::PREEMPTED || state == S::RECALLED) throw ControllerError(kStopped, what + " (stopped)");
    if (state == S::LOST) lost(what);
    if (!result) throw ControllerError(ControllerError::kLimit, what + ", without a reason");
    throw ros1::decodeError(result->error_code, result->error_string, what);
  }

  void waitHand(Hand& h) {
    if (!h.target) return;
    const int finger = h.group->variables.front();
    while (std::abs(observed()[finger] - 0.5 * *h.target) > kHandTolerance) {
      if (Clock::now() > h.deadline) lost(h.group->name + ": the hand did not reach its opening in time");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    h.target.reset();
  }
};

RosController::RosController(const geometry::RobotModel& robot, const RosControllerOptions& options)
    : impl_(std::make_unique<Impl>(robot, options)) {
  Impl& m = *impl_;
  ros1::joinRos("cellplan", options.connect_timeout_s);
  m.q = robot.defaultConfiguration();
  m.seen.assign(static_cast<std::size_t>(robot.variableCount()), false);
  m.node = std::make_unique<ros::NodeHandle>();
  m.node->setCallbackQueue(&m.queue);
  m.stop_node = std::make_unique<ros::NodeHandle>();  // the stop's: publishes only, spins nothing
  m.spinner = std::make_unique<ros::AsyncSpinner>(2, &m.queue);
  m.spinner->start();
  m.joint_states = m.node->subscribe(options.joint_states, 100, &Impl::onJointState, impl_.get(),
                                     ros::TransportHints().tcpNoDelay());
  for (const auto& [name, action] : options.actions) {
    const geometry::JointGroup* g = robot.findGroup(name);
    if (!g)
      throw ControllerError(kInvalidParams, "the robot has no joint group '" + name + "' (ros actions in cell.yaml)");
    Impl::Group& group = m.groups[name];
    group.group = g, group.action = action;
    group.client = std::make_unique<Client>(*m.node, action, &m.queue);
    group.cancel = m.stop_node->advertise<actionlib_msgs::GoalID>(action + "/cancel", 10);
  }
  for (const auto& [name, service] : options.hands) {
    const geometry::JointGroup* g = robot.findGroup(name);
    if (!g) throw ControllerError(kInvalidParams, "the robot has no hand '" + name + "' (ros hands in cell.yaml)");
    m.hands[name] = {g, service, std::nullopt, {}};
  }
  const auto deadline = ros::WallTime::now() + ros::WallDuration(options.connect_timeout_s);
  for (auto& [name, g] : m.groups) {
    const ros::WallDuration left = deadline - ros::WallTime::now();
    if (left <= ros::WallDuration(0) || !g.client->waitForActionServerToStart(ros::Duration(left.toSec())))
      lost("no action server " + g.action + " for " + name + " (is hrpsys_ros_bridge or hironx-sim --ros running?)");
  }
  // The first joint states, so that the robot's state is known before anything is sent.
  for (;;) {
    try {
      m.observed();
      break;
    } catch (const ControllerError&) {
      if (ros::WallTime::now() > deadline) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

RosController::~RosController() {
  impl_->spinner->stop();
  impl_->groups.clear();  // the action clients before the node they use
}

void RosController::setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) {
  impl_->send(impl_->groupOf(group), {angles}, {tm});
}

void RosController::setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                                  const std::vector<double>& tms) {
  if (angles.size() != tms.size() || angles.empty())
    throw ControllerError(kInvalidParams, group + ": angles and tms differ in count or are empty");
  impl_->send(impl_->groupOf(group), angles, tms);
}

void RosController::waitInterpolationOfGroup(const std::string& group) {
  if (const auto h = impl_->hands.find(group); h != impl_->hands.end()) return impl_->waitHand(h->second);
  impl_->wait(impl_->groupOf(group));
}

void RosController::clearOfGroup(const std::string& group, double) {
  if (impl_->hands.count(group)) return;  // a hand's command is a single move, stopped with its arm
  Impl::Group& g = impl_->groupOf(group);
  actionlib_msgs::GoalID all;  // stamp 0 and no id: every goal on the server (actionlib's convention)
  g.cancel.publish(all);
  if (g.cancel.getNumSubscribers() == 0)
    lost("the stop of " + group + " reached no action server (" + g.action + "/cancel)");
}

void RosController::setHandWidth(const std::string& hand, double width, double tm) {
  const auto it = impl_->hands.find(hand);
  if (it == impl_->hands.end()) throw ControllerError(kInvalidParams, "no hand service for '" + hand + "'");
  Impl::Hand& h = it->second;
  ros::ServiceClient client = impl_->node->serviceClient<cellplan_msgs::SetHandWidth>(h.service);
  if (!client.waitForExistence(ros::Duration(impl_->options.connect_timeout_s))) lost("no hand service " + h.service);
  cellplan_msgs::SetHandWidth call;
  call.request.width = width;
  call.request.tm = tm;
  if (!client.call(call)) lost("the hand service " + h.service + " did not answer");
  if (!call.response.ok)
    throw ros1::decodeError(control_msgs::FollowJointTrajectoryResult::INVALID_GOAL, call.response.message,
                            hand + " refused by " + h.service);
  h.target = width;
  h.deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tm + kWaitMargin));
}

void RosController::servoOn() {
  throw ControllerError(ControllerError::kServoOff,
                        "hrpsys_ros_bridge offers no servo service on ROS: switch the servos on at the robot");
}
void RosController::servoOff() {
  throw ControllerError(ControllerError::kServoOff,
                        "hrpsys_ros_bridge offers no servo service on ROS: switch the servos off at the robot");
}

void RosController::goInitial(double tm) {
  const Eigen::VectorXd target = impl_->robot.namedPose("initial");
  for (auto& [name, g] : impl_->groups) impl_->send(g, {geometry::groupValues(*g.group, target)}, {tm});
}
void RosController::goOffPose(double tm) {
  const Eigen::VectorXd target = impl_->robot.namedPose("off");
  for (auto& [name, g] : impl_->groups) impl_->send(g, {geometry::groupValues(*g.group, target)}, {tm});
}

Eigen::VectorXd RosController::jointAngles() { return impl_->observed(); }

bool RosController::isEmpty() {
  for (auto& [name, g] : impl_->groups)
    if (g.goal && g.goal->getCommState() != actionlib::CommState::DONE) return false;
  const Eigen::VectorXd q = impl_->observed();
  for (auto& [name, h] : impl_->hands)
    if (h.target && std::abs(q[h.group->variables.front()] - 0.5 * *h.target) > kHandTolerance) return false;
  return true;
}

ControllerStatus RosController::status() {
  impl_->observed();  // throws when the robot's state is not known
  return {true, false};
}

}  // namespace cellplan::execution

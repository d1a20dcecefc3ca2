// hironx-sim's ROS server. Threads, and who owns what:
// - the spinner (4 threads) runs the action servers' goal and cancel callbacks and the hand
//   services; a goal callback only validates the message and hands the motion on;
// - the stop thread: its own subscriber on every <action>/cancel, on a callback queue of its own,
//   stops the group (and an arm's hand) the moment a cancel arrives, whatever goal it names and
//   whether or not a goal is running: no actionlib lock, no goal callback, no check delays it;
// - the checker thread (sim::CommandQueue, as the JSON server's) runs MotionModel::command
//   (limits, collisions: many ms for a long trajectory), one command at a time;
// - the interpolation thread moves the robot (sim::interpolate);
// - the main thread publishes /joint_states at 100 Hz and finishes goals whose group came to rest.
// Goal handles are never touched under this file's mutex by a thread that does not already hold
// actionlib's lock (the checker and the main thread take the goal out first, then answer it), so
// the two locks are always taken in one order.

#include "execution/ros_simulator.h"

#include <actionlib/server/action_server.h>
#include <actionlib_msgs/GoalID.h>
#include <cellplan_msgs/SetHandWidth.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "execution/command_check.h"
#include "execution/ros_controller.h"
#include "geometry/errors.h"
#include "ros_module.h"
#include "ros_wire.h"
#include "simulator_motion.h"

namespace cellplan::execution {
namespace {

using Action = control_msgs::FollowJointTrajectoryAction;
using Server = actionlib::ActionServer<Action>;
using Result = control_msgs::FollowJointTrajectoryResult;

constexpr int kRosClient = 1;          // the motion model's client id of every ROS command
constexpr double kMaxTm = 3600.0;      // s: the longest segment, as the JSON server
constexpr double kStatePeriod = 0.01;  // s between /joint_states messages

std::atomic<bool> stop_requested{false};
void onSignal(int) { stop_requested = true; }

void logStop(const std::string& cause, const sim::StopResult& r) {
  std::cerr << "hironx-sim: stop (" << cause << ") at sim time " << r.state.time << " s, "
            << (r.moving ? "was moving" : "nothing was moving") << std::endl;
}

Result failure(int error_code, const ControllerError& e) {
  Result r;
  r.error_code = error_code;
  r.error_string = ros1::encodeError(e);
  return r;
}

// One body group's action server and the goal it runs.
class GroupServer {
 public:
  // hand: the arm's hand, stopped with it (a step moves both); may be null.
  GroupServer(ros::NodeHandle& node, ros::NodeHandle& stop_node, const std::string& action,
              const geometry::JointGroup& group, const geometry::JointGroup* hand, sim::MotionModel& model,
              sim::CommandQueue& commands)
      : group_(group),
        hand_(hand),
        model_(model),
        commands_(commands),
        server_(
            node, action, [this](Server::GoalHandle g) { onGoal(g); }, [this](Server::GoalHandle g) { onCancel(g); },
            false) {
    stop_ = stop_node.subscribe<actionlib_msgs::GoalID>(
        action + "/cancel", 10, [this](const actionlib_msgs::GoalID::ConstPtr&) { stop(); }, ros::VoidConstPtr(),
        ros::TransportHints().tcpNoDelay());
    server_.start();
  }

  // Called at every joint-state tick: the goal whose motion is queued and done succeeds.
  void finishIfDone() {
    std::optional<Server::GoalHandle> done;
    {
      std::lock_guard lock(mutex_);
      if (goal_ && queued_ && model_.idle(&group_)) done = std::exchange(goal_, std::nullopt);
    }
    if (done) done->setSucceeded(Result());
  }

 private:
  void onGoal(Server::GoalHandle g) {
    std::vector<sim::GroupMotion> motion(1);
    motion[0].group = &group_;
    try {
      ros1::groupPoints(model_.robot(), group_, g.getGoal()->trajectory, motion[0].angles, motion[0].tms);
    } catch (const ControllerError& e) {
      return g.setRejected(failure(Result::INVALID_JOINTS, e), e.what());
    }
    for (double tm : motion[0].tms) {
      if (tm > kMaxTm) {
        const ControllerError e(kInvalidParams, group_.name + ": a segment's time must be at most 3600 s");
        return g.setRejected(failure(Result::INVALID_GOAL, e), e.what());
      }
    }
    std::lock_guard lock(mutex_);
    if (goal_) {
      const ControllerError e(ControllerError::kBusy, group_.name + " is running another goal");
      return g.setRejected(failure(Result::INVALID_GOAL, e), e.what());
    }
    g.setAccepted();
    goal_ = g, queued_ = false;
    const std::string id = g.getGoalID().id;
    commands_.submit(kRosClient, std::move(motion),
                     [this, id](std::optional<ControllerError> error) { checked(id, error); });
  }

  // The checker's verdict on the goal `id`: queued, or aborted with the reason.
  void checked(const std::string& id, const std::optional<ControllerError>& error) {
    std::optional<Server::GoalHandle> failed;
    {
      std::lock_guard lock(mutex_);
      if (!goal_ || goal_->getGoalID().id != id) return;  // cancelled meanwhile
      if (!error) {
        queued_ = true;
        return;
      }
      failed = std::exchange(goal_, std::nullopt);
    }
    std::cerr << "hironx-sim: " << group_.name << "'s goal aborted: " << error->what() << std::endl;
    failed->setAborted(failure(Result::INVALID_GOAL, *error), error->what());
  }

  void stop() {
    logStop("cancel: " + group_.name, model_.stop(&group_));
    if (hand_) logStop("cancel: " + group_.name + "'s hand " + hand_->name, model_.stop(hand_));
  }

  // The goal's answer. The stop thread stops the group on the same message; stopped here too, so
  // that a goal is never answered cancelled while its group still moves, whichever runs first.
  void onCancel(Server::GoalHandle g) {
    model_.stop(&group_);
    std::lock_guard lock(mutex_);
    if (goal_ && goal_->getGoalID().id == g.getGoalID().id) goal_.reset();
    g.setCanceled(Result(), "stopped");
  }

  const geometry::JointGroup& group_;
  const geometry::JointGroup* hand_;
  sim::MotionModel& model_;
  sim::CommandQueue& commands_;
  std::mutex mutex_;
  std::optional<Server::GoalHandle> goal_;
  bool queued_ = false;
  ros::Subscriber stop_;
  Server server_;  // last: its callbacks use the members above
};

// A hand's service: the opening checked and queued like any motion command, then answered.
ros::ServiceServer handService(ros::NodeHandle& node, const std::string& name, const geometry::JointGroup& hand,
                               sim::MotionModel& model, sim::CommandQueue& commands) {
  using Srv = cellplan_msgs::SetHandWidth;
  const std::function<bool(Srv::Request&, Srv::Response&)> serve = [&hand, &model, &commands](Srv::Request& req,
                                                                                              Srv::Response& res) {
    const geometry::RobotModel& robot = model.robot();
    const int finger = hand.variables.front();
    std::promise<std::optional<ControllerError>> verdict;
    if (!std::isfinite(req.width) || req.width < 2 * robot.lowerLimits()[finger] ||
        req.width > 2 * robot.upperLimits()[finger] || !(req.tm > 0.0) || req.tm > kMaxTm) {
      verdict.set_value(ControllerError(kInvalidParams,
                                        hand.name + ": width within twice the finger's limits and tm in (0, 3600] s"));
    } else {
      sim::GroupMotion m{&hand,
                         {Eigen::VectorXd::Constant(static_cast<Eigen::Index>(hand.variables.size()), 0.5 * req.width)},
                         {req.tm}};
      commands.submit(kRosClient, {m}, [&verdict](std::optional<ControllerError> e) { verdict.set_value(e); });
    }
    const auto error = verdict.get_future().get();
    res.ok = !error;
    res.message = error ? ros1::encodeError(*error) : "";
    return true;
  };
  return node.advertiseService<Srv::Request, Srv::Response>(name, serve);
}

sensor_msgs::JointState jointStateMessage(const geometry::RobotModel& robot, const sim::JointState& now,
                                          const sim::JointState& before) {
  sensor_msgs::JointState m;
  m.header.stamp = ros::Time::now();
  const double dt = now.time - before.time;
  for (int v = 0; v < robot.variableCount(); ++v) {
    m.name.push_back(robot.variableName(v));
    m.position.push_back(now.q[v]);
    m.velocity.push_back(dt > 0 ? (now.q[v] - before.q[v]) / dt : 0.0);
  }
  return m;
}

void refuseJsonOnly(const SimulatorOptions& o) {
  const SimulatorOptions json_defaults;
  const auto refuse = [](bool given, const char* option) {
    if (given) throw geometry::InputError(std::string(option) + " is the JSON-RPC server's: not served with --ros");
  };
  refuse(!o.record.empty(), "--record");
  refuse(o.drop_after != json_defaults.drop_after, "--drop-after");
  refuse(o.delay_ms != json_defaults.delay_ms, "--delay-ms");
  refuse(o.alarm_after != json_defaults.alarm_after, "--alarm-after");
  refuse(o.port != json_defaults.port, "--port");
}

}  // namespace

int runRosSimulatorInModule(const SimulatorOptions& options) {
  sim::checkOptions(options);
  refuseJsonOnly(options);
  const auto model_owned = sim::motionModelFor(options);
  sim::MotionModel& model = *model_owned;
  const geometry::RobotModel& robot = model.robot();
  model.take(kRosClient);
  try {
    ros1::joinRos("hironx_sim", 5.0);
  } catch (const ControllerError& e) {
    throw geometry::InputError(std::string("--ros: ") + e.what());
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  std::thread interpolator([&] {
    sim::interpolate(model, options.time_scale, stop_requested, [](const sim::MotionEvents& e) {
      for (const std::string& hold : e.holds) std::cerr << "hironx-sim: " << hold << std::endl;
      if (e.fault) logStop(e.cause + ": " + *e.fault, e.stop);
    });
  });
  {
    ros::CallbackQueue queue, stop_queue;
    ros::NodeHandle node, stop_node;
    node.setCallbackQueue(&queue);
    stop_node.setCallbackQueue(&stop_queue);
    sim::CommandQueue commands(model);
    std::vector<std::unique_ptr<GroupServer>> servers;
    const RosControllerOptions names;
    for (const auto& [group, action] : names.actions) {
      const auto* g = robot.findGroup(group);
      if (!g) continue;
      const geometry::JointGroup* hand = nullptr;
      for (const auto& arm : robot.arms())
        if (&robot.groups()[arm.group] == g && arm.hand) hand = &robot.groups()[*arm.hand];
      servers.push_back(std::make_unique<GroupServer>(node, stop_node, action, *g, hand, model, commands));
    }
    std::vector<ros::ServiceServer> hands;
    for (const auto& [hand, service] : names.hands)
      if (const auto* g = robot.findGroup(hand)) hands.push_back(handService(node, service, *g, model, commands));
    ros::Publisher joint_states = node.advertise<sensor_msgs::JointState>(names.joint_states, 10);
    ros::AsyncSpinner spinner(4, &queue), stopper(1, &stop_queue);
    spinner.start();
    stopper.start();
    std::cout << "hironx-sim serving ROS at " << ros::master::getURI() << std::endl;

    sim::JointState before = model.state();
    while (!stop_requested && ros::ok()) {
      ros::WallDuration(kStatePeriod).sleep();
      const sim::JointState now = model.state();
      joint_states.publish(jointStateMessage(robot, now, before));
      before = now;
      for (auto& s : servers) s->finishIfDone();
    }
    stopper.stop();
    spinner.stop();
    servers.clear();
  }
  stop_requested = true;
  interpolator.join();
  ros::shutdown();
  return 0;
}

}  // namespace cellplan::execution

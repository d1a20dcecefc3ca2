#include "execution/executor.h"

#include <chrono>
#include <cmath>
#include <thread>
#include <limits>
#include <nlohmann/json.hpp>

#include "execution/pos_file.h"

namespace cellplan::execution {
namespace {

using geometry::groupValues;
using nlohmann::json;

const char* const kBodyGroups[] = {"torso", "head", "rarm", "larm"};

bool groupMoves(const geometry::JointGroup& g, const std::vector<Eigen::VectorXd>& path) {
  for (const auto& q : path) {
    if ((groupValues(g, q) - groupValues(g, path.front())).cwiseAbs().maxCoeff() > 1e-9) return true;
  }
  return false;
}

void stopAll(const geometry::RobotModel& robot, Controller& controller) {
  for (const char* name : kBodyGroups) {
    if (!robot.findGroup(name)) continue;
    try {
      controller.clearOfGroup(name, 0.0);
    } catch (const ControllerError&) {
      // Stopping is best effort: a controller that is gone is not moving either.
    }
  }
}

// Sends one timed step to every group it moves, then waits for them. Returns the motion time.
double runStep(const geometry::RobotModel& robot, const TimedPath& timed, Controller& controller,
               const ExecutionOptions& options) {
  const auto samples = timed.sample(options.sample_period);
  std::vector<const geometry::JointGroup*> moving;
  for (const char* name : kBodyGroups) {
    const auto* g = robot.findGroup(name);
    if (g && groupMoves(*g, timed.waypoints())) moving.push_back(g);
  }
  for (const auto* g : moving) {
    std::vector<Eigen::VectorXd> angles;
    std::vector<double> tms;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (samples[k].first - samples[k - 1].first <= 0.0) continue;
      angles.push_back(groupValues(*g, samples[k].second));
      tms.push_back(samples[k].first - samples[k - 1].first);
    }
    if (!angles.empty()) controller.setJointAnglesSequenceOfGroup(g->name, angles, tms);
  }
  // Hands: open or close to the step's last width over the step's duration.
  std::vector<std::string> hands;
  for (const auto& arm : robot.arms()) {
    if (!arm.hand) continue;
    const auto& hand = robot.groups()[*arm.hand];
    if (!groupMoves(hand, timed.waypoints())) continue;
    const double width = 2.0 * timed.waypoints().back()[hand.variables.front()];
    controller.setHandWidth(hand.name, width, std::max(timed.duration(), 1e-3));
    hands.push_back(hand.name);
  }
  for (const auto* g : moving) controller.waitInterpolationOfGroup(g->name);
  for (const auto& h : hands) controller.waitInterpolationOfGroup(h);
  return timed.duration();
}

// Sets the hands to the widths a step starts with, when only they differ (e.g. the plan starts
// with the hand open and the robot has it closed). Returns the time it took.
double handsToStart(const geometry::RobotModel& robot, const Eigen::VectorXd& here, const Eigen::VectorXd& start,
                    Controller& controller, const TimingLimits& limits, double tolerance) {
  double longest = 0.0;
  for (const auto& arm : robot.arms()) {
    if (!arm.hand) continue;
    const auto& hand = robot.groups()[*arm.hand];
    const int v = hand.variables.front();
    if (std::abs(here[v] - start[v]) <= tolerance) continue;
    const double tm = std::max(0.1, 2.0 * std::abs(here[v] - start[v]) / limits.velocity[v]);
    controller.setHandWidth(hand.name, 2.0 * start[v], tm);
    controller.waitInterpolationOfGroup(hand.name);
    longest = std::max(longest, tm);
  }
  return longest;
}

bool handsDiffer(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tolerance,
                 bool& body_differs) {
  bool hands = false;
  body_differs = false;
  std::vector<bool> is_hand(static_cast<std::size_t>(robot.variableCount()), false);
  for (const auto& arm : robot.arms()) {
    if (arm.hand) {
      for (int v : robot.groups()[*arm.hand].variables) is_hand[static_cast<std::size_t>(v)] = true;
    }
  }
  for (int v = 0; v < robot.variableCount(); ++v) {
    if (std::abs(a[v] - b[v]) <= tolerance) continue;
    (is_hand[static_cast<std::size_t>(v)] ? hands : body_differs) = true;
  }
  return hands;
}

}  // namespace

std::vector<Eigen::VectorXd> remainingPath(const TimedPath& step, const Eigen::VectorXd& q, double sample_period,
                                           double& distance) {
  double nearest_time = 0.0, nearest = std::numeric_limits<double>::infinity();
  for (const auto& [t, p] : step.sample(sample_period / 4)) {
    const double d = (p - q).cwiseAbs().maxCoeff();
    if (d < nearest) nearest = d, nearest_time = t;
  }
  distance = nearest;
  std::vector<Eigen::VectorXd> path{q};
  for (std::size_t i = 0; i < step.waypoints().size(); ++i) {
    if (step.waypointTimes()[i] > nearest_time + 1e-9) path.push_back(step.waypoints()[i]);
  }
  if (path.size() == 1) path.push_back(step.waypoints().back());
  return path;
}

ExecutionResult executePlan(const geometry::RobotModel& robot, const planning::Plan& plan, Controller& controller,
                            const ExecutionOptions& options, const std::function<void(const std::string&)>& log) {
  ExecutionResult result;
  const TimingLimits limits = timingLimits(robot, options.timing);
  auto emit = [&](const json& j) {
    if (log) log(j.dump());
  };
  for (std::size_t i = options.resume_from; i < plan.steps.size(); ++i) {
    const planning::PlanStep& step = plan.steps[i];
    json line{{"step", i}, {"kind", std::string(planning::toString(step.kind))}, {"arm", step.arm}};
    try {
      const TimedPath timed = parameterize(step.path, limits);
      // Start from where the robot is: the end of the previous step, or somewhere on this one
      // when resuming after a fault.
      // After a fault the robot may still be finishing what it had received: let it settle.
      for (int k = 0; k < 6000 && !controller.isEmpty(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      Eigen::VectorXd here = controller.jointAngles();
      bool body_off = false;
      if (handsDiffer(robot, here, step.path.front(), options.tolerance, body_off) && !body_off) {
        result.motion_time += handsToStart(robot, here, step.path.front(), controller, limits, options.tolerance);
        here = controller.jointAngles();
      }
      const bool on_start = (here - step.path.front()).cwiseAbs().maxCoeff() <= options.tolerance;
      TimedPath to_run = timed;
      if (!on_start) {
        double off_path = 0.0;
        const auto rest = remainingPath(timed, here, options.sample_period, off_path);
        if (off_path > options.resume_distance) {
          throw ControllerError(-32011, "the robot is " + std::to_string(off_path) + " rad from this step's path; "
                                        "resume from the step it stopped on");
        }
        to_run = parameterize(rest, limits);
      }
      const double duration = runStep(robot, to_run, controller, options);
      const Eigen::VectorXd reached = controller.jointAngles();
      const double error = (reached - step.path.back()).cwiseAbs().maxCoeff();
      if (error > options.tolerance) {
        throw ControllerError(-32010, "reached joint angles are " + std::to_string(error) + " from the command");
      }
      result.motion_time += duration;
      result.steps_done = i + 1;
      line.update({{"status", "done"}, {"duration_s", duration}, {"max_error", error}, {"resumed", !on_start}});
      emit(line);
    } catch (const ControllerError& e) {
      stopAll(robot, controller);
      result.failed_step = i;
      result.reason = e.what();
      line.update({{"status", "fault"}, {"code", e.code()}, {"reason", e.what()}});
      emit(line);
      return result;
    }
  }
  result.ok = true;
  return result;
}

}  // namespace cellplan::execution

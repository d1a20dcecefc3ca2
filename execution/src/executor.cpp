#include "execution/executor.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <thread>
#include <tuple>

#include "execution/pos_file.h"
#include "planning/object_carry.h"

namespace cellplan::execution {
namespace {

using geometry::groupValues;

const char* const kBodyGroups[] = {"torso", "head", "rarm", "larm"};

bool groupMoves(const geometry::JointGroup& g, const std::vector<Eigen::VectorXd>& path) {
  for (const auto& q : path) {
    if ((groupValues(g, q) - groupValues(g, path.front())).cwiseAbs().maxCoeff() > 1e-9) return true;
  }
  return false;
}

// A step during which both hands hold the object and an arm moves is a closed chain: the arms
// must start together, or the one that starts first pulls against the other (hironx-sim --plan
// refuses each arm's part alone). Refused, before anything moves, on a controller that starts
// each group on its own, with what to use instead.
void requireGroupsTogether(const geometry::RobotModel& robot, const planning::Plan& plan, std::size_t first,
                           const Controller& controller, std::size_t& failed) {
  if (controller.startsGroupsTogether()) return;
  planning::ObjectCarry carry(robot, geometry::Pose::Identity());
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const planning::PlanStep& step = plan.steps[i];
    bool arm_moves = false;
    for (const geometry::Arm& arm : robot.arms())
      arm_moves = arm_moves || groupMoves(robot.groups()[arm.group], step.path);
    if (i >= first && carry.holder() && carry.secondHand() && arm_moves) {
      failed = i;
      throw ControllerError(ControllerError::kUnsupported,
                            "step " + std::to_string(i) + " (" + std::string(planning::toString(step.kind)) +
                                ") moves the arms while both hands hold the object, and this controller starts each "
                                "group's motion on its own (the ROS interface: one FollowJointTrajectory goal per "
                                "group, each started as it arrives): the arms would strain it. Run two-hand plans "
                                "on hironx-sim, or on the real robot as a .pos pattern (cellplan execute "
                                "--export-pos), which plays every joint on one time line");
    }
    carry.finish(step);
  }
}

// Stops every group; says whether the stop is confirmed: every group's stop answered and the
// arms then seen still. A controller that does not answer may still be moving: never claimed.
std::pair<bool, std::string> stopAll(const geometry::RobotModel& robot, Controller& controller) {
  std::string unanswered;
  for (const char* name : kBodyGroups) {
    if (!robot.findGroup(name)) continue;
    try {
      controller.clearOfGroup(name, 0.0);
    } catch (const ControllerError& e) {
      if (unanswered.empty()) unanswered = std::string(name) + ": " + e.what();
    }
  }
  if (!unanswered.empty()) return {false, "the stop was not answered (" + unanswered + ")"};
  try {
    if (armsStill(controller))
      return {true, "both arms stopped (confirmed: the controller answered and the arms are still)"};
    return {false, "the controller answered the stop but the arms are still moving"};
  } catch (const ControllerError& e) {
    return {false, std::string("the stop was answered but the arms could not be seen afterwards (") + e.what() + ")"};
  }
}

// Sends one timed step to every group it moves, then waits for them. Returns the motion time.
double runStep(const geometry::RobotModel& robot, const TimedPath& timed, Controller& controller,
               const ExecutionOptions& options) {
  const auto points = executedPoints(timed, options.sample_period);
  std::vector<const geometry::JointGroup*> moving;
  for (const char* name : kBodyGroups) {
    const auto* g = robot.findGroup(name);
    if (g && groupMoves(*g, timed.waypoints())) moving.push_back(g);
  }
  // Every moving group on one time line, in one command: both arms carrying an object together
  // keep their hands' relative pose only if they start at the same instant.
  std::vector<std::string> names;
  std::vector<std::vector<Eigen::VectorXd>> angles(moving.size());
  std::vector<double> tms;
  for (std::size_t k = 1; k < points.size(); ++k) tms.push_back(points[k].first);
  for (std::size_t i = 0; i < moving.size(); ++i) {
    names.push_back(moving[i]->name);
    for (std::size_t k = 1; k < points.size(); ++k) angles[i].push_back(groupValues(*moving[i], points[k].second));
  }
  if (!tms.empty() && moving.size() == 1) controller.setJointAnglesSequenceOfGroup(names.front(), angles.front(), tms);
  if (!tms.empty() && moving.size() > 1) controller.setJointAnglesSequenceOfGroups(names, angles, tms);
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

bool handsDiffer(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                 double tolerance, bool& body_differs) {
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

std::vector<Eigen::VectorXd> remainingPath(const geometry::RobotModel& robot, const TimedPath& step,
                                           const Eigen::VectorXd& q, double sample_period, double& distance) {
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(robot.variableCount());
  for (int v = 0; v < robot.variableCount(); ++v)
    if (robot.joint(robot.variableJoint(v)).type == geometry::JointType::kPrismatic) weight[v] = 25.0;
  double nearest_time = 0.0, nearest = std::numeric_limits<double>::infinity();
  for (const auto& [t, p] : step.sample(sample_period / 4)) {
    const double d = (p - q).cwiseAbs().cwiseProduct(weight).maxCoeff();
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

bool armsStill(Controller& controller, double interval_s) {
  const Eigen::VectorXd before = controller.jointAngles();
  std::this_thread::sleep_for(std::chrono::duration<double>(interval_s));
  return (controller.jointAngles() - before).cwiseAbs().maxCoeff() <= 1e-6;
}

std::optional<std::size_t> stepAt(const geometry::RobotModel& robot, const planning::Plan& plan,
                                  const Eigen::VectorXd& q, const TimingLimits& limits, double sample_period,
                                  double distance, std::size_t* nearest, double* off) {
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_step = 0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const auto& path = plan.steps[i].path;
    const bool at_end = (q - path.back()).cwiseAbs().maxCoeff() <= 1e-9;
    if (at_end && i + 1 < plan.steps.size()) continue;  // on the next step's start
    double d = 0.0;
    remainingPath(robot, parameterize(path, limits), q, sample_period, d);
    if (d <= distance) return i;
    if (d < best) best = d, best_step = i;
  }
  if (nearest) *nearest = best_step;
  if (off) *off = best;
  return std::nullopt;
}

namespace {

// Where the robot is when a step starts is read, not assumed: the end of the previous step, or,
// when resuming, anywhere along this one. Refused when it is on another step's path or on none.
void requireOnStep(const geometry::RobotModel& robot, const planning::Plan& plan, std::size_t i,
                   const Eigen::VectorXd& here, double off_path, const TimingLimits& limits,
                   const ExecutionOptions& options) {
  std::ostringstream why;
  why << std::fixed << std::setprecision(3) << "the robot is " << off_path << " rad from step " << i << "'s path; ";
  std::size_t nearest = 0;
  double off = 0.0;
  if (const auto on = stepAt(robot, plan, here, limits, options.sample_period, options.resume_distance, &nearest, &off))
    why << "it is on step " << *on << "'s: resume from " << *on;
  else
    why << "it is on no step of the plan (nearest: step " << nearest << ", " << off
        << " rad away): bring it onto the plan first";
  throw ControllerError(-32011, why.str());
}

// A fresh run whose robot does not stand where the step starts: nothing is bridged unasked.
void requireOnStart(const geometry::RobotModel& robot, const planning::Plan& plan, std::size_t i,
                    const Eigen::VectorXd& here, const ExecutionOptions& options) {
  const Eigen::VectorXd& start = plan.steps[i].path.front();
  int worst = 0;
  (here - start).cwiseAbs().maxCoeff(&worst);
  std::ostringstream why;
  why << std::fixed << std::setprecision(4) << "the robot is not where step " << i
      << " starts: " << robot.variableName(worst) << " is " << here[worst] << ", the plan starts at " << start[worst]
      << " (at most " << options.tolerance << " apart): bring the robot there, or resume (--resume-from) to "
      << "run from where it is";
  throw ControllerError(-32011, why.str());
}

// After an alarm that the operator has cleared, or servos switched off, a resume switches them on.
void servosOnForResume(Controller& controller, const ExecutionOptions& options,
                       const std::function<void(const ExecutionEvent&)>& emit) {
  const ControllerStatus status = controller.status();
  if (status.servo_on && !status.alarm) return;
  if (!options.resume) {
    throw ControllerError(status.alarm ? ControllerError::kServoAlarm : ControllerError::kServoOff,
                          status.alarm ? "servo alarm: clear its cause, then resume to switch the servos back on"
                                       : "the servos are off: resume to switch them on");
  }
  controller.servoOn();
  const ControllerStatus after = controller.status();
  if (!after.servo_on || after.alarm)
    throw ControllerError(ControllerError::kServoAlarm, "the servos did not come back on");
  emit(ServosOn{status.alarm});
}

}  // namespace

ExecutionResult executePlan(const MotionChecker& checker, const planning::Plan& plan, Controller& controller,
                            const ExecutionOptions& options, const ExecutionEvents& events) {
  const geometry::RobotModel& robot = checker.robot();
  ExecutionResult result;
  const TimingLimits limits = timingLimits(robot, options.timing);
  const auto emit = [&](const ExecutionEvent& e) {
    if (events) events(e);
  };
  std::size_t i = options.resume_from;
  // sent: whether any motion of the failed step had been sent. The stop is made and observed
  // either way: what the robot does is read, not assumed.
  const auto fault = [&](const ControllerError& e, bool sent) {
    result.failed_step = i;
    result.reason = e.what();
    std::tie(result.stop_confirmed, result.stop) = stopAll(robot, controller);
    StepFault event{i, std::nullopt, std::nullopt, e.code(), e.what(), sent, result.stop_confirmed, result.stop};
    if (i < plan.steps.size())
      event.kind = std::string(planning::toString(plan.steps[i].kind)), event.arm = plan.steps[i].arm;
    emit(event);
    return result;
  };
  // The whole plan is checked before the first command: a step that collides is refused with
  // nothing moved. A step that starts off its path (resuming) is checked again below, from
  // where the robot actually is.
  try {
    const auto t = std::chrono::steady_clock::now();
    requireGroupsTogether(robot, plan, options.resume_from, controller, i);
    const std::size_t checks = checkPlan(checker, plan, limits, options.sample_period, options.resume_from, &i);
    emit(PlanChecked{plan.steps.size() - options.resume_from, checker.checksCell(), checks,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count()});
    servosOnForResume(controller, options, emit);
  } catch (const ControllerError& e) {
    result.refused = true;
    return fault(e, false);
  }
  for (; i < plan.steps.size(); ++i) {
    const planning::PlanStep& step = plan.steps[i];
    bool sent = false;
    try {
      const TimedPath timed = parameterize(step.path, limits);
      // After a fault the robot may still be finishing what it had received: let it settle.
      for (int k = 0; k < 6000 && !controller.isEmpty(); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      Eigen::VectorXd here = controller.jointAngles();
      bool body_off = false;
      // A fresh run sets the hands to where the plan starts them. A resume does not: a hand may
      // be closed on the object, and goes on from where it is, along the step, like the arms.
      const bool resuming = options.resume || options.resume_from > 0;
      if (!resuming && handsDiffer(robot, here, step.path.front(), options.tolerance, body_off) && !body_off) {
        sent = true;
        result.motion_time += handsToStart(robot, here, step.path.front(), controller, limits, options.tolerance);
        here = controller.jointAngles();
      }
      const bool on_start = (here - step.path.front()).cwiseAbs().maxCoeff() <= options.tolerance;
      TimedPath to_run = timed;
      if (!on_start) {
        // Only a resume starts away from the step's start; a fresh run starts where the plan does.
        if (!resuming) requireOnStart(robot, plan, i, here, options);
        double off_path = 0.0;
        const auto rest = remainingPath(robot, timed, here, options.sample_period, off_path);
        if (off_path > options.resume_distance) requireOnStep(robot, plan, i, here, off_path, limits, options);
        to_run = parameterize(rest, limits);
        // The way from where the robot is, with the object where it is during this step.
        checker.checkInStep(plan, i, to_run, options.sample_period);
      }
      sent = true;
      const double duration = runStep(robot, to_run, controller, options);
      const Eigen::VectorXd reached = controller.jointAngles();
      const double error = (reached - step.path.back()).cwiseAbs().maxCoeff();
      if (error > options.tolerance) {
        throw ControllerError(-32010, "reached joint angles are " + std::to_string(error) + " from the command");
      }
      result.motion_time += duration;
      result.steps_done = i + 1;
      emit(StepDone{i, std::string(planning::toString(step.kind)), step.arm, duration, error, !on_start});
    } catch (const ControllerError& e) {
      return fault(e, sent);
    }
  }
  result.ok = true;
  return result;
}

}  // namespace cellplan::execution

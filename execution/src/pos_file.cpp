#include "execution/pos_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "execution/controller.h"
#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::execution {

std::vector<int> controllerJoints(const geometry::RobotModel& robot) {
  std::vector<int> variables;
  for (const char* group : {"torso", "head", "rarm", "larm"}) {
    const auto& g = robot.groupNamed(group);
    variables.insert(variables.end(), g.variables.begin(), g.variables.end());
  }
  return variables;
}

double controllerCycle(const geometry::RobotModel& robot) {
  const auto& controller = robot.description().controller;
  if (!controller) {
    throw geometry::InputError(
        robot.description().source.string() +
        ": names no controller cycle (\"controller\": {\"cycle_s\": ...}), which a .pos pattern is "
        "written at");
  }
  return controller->cycle_s;
}

std::vector<std::pair<double, Eigen::VectorXd>> patternPoints(const TimedPath& path, double cycle) {
  // Lines on the cycle's grid only: a last line off it would be a shorter move, and two lines at
  // one time a 1 s one. The small stretch onto the grid only slows the path.
  const int n = std::max(1, static_cast<int>(std::ceil(path.duration() / cycle - 1e-9)));
  std::vector<std::pair<double, Eigen::VectorXd>> points;
  Eigen::VectorXd q;
  for (int k = 0; k <= n; ++k) {
    path.evaluate(path.duration() * k / n, q);
    points.emplace_back(k == 0 ? 0.0 : cycle, q);
  }
  return points;
}

Sampling patternSampling(double cycle) {
  return [cycle](const TimedPath& path) { return patternPoints(path, cycle); };
}

TimingLimits patternLimits(const geometry::RobotModel& robot, const TimingLimits& limits,
                           std::vector<std::string>* lowered) {
  TimingLimits out = limits;
  for (int v : controllerJoints(robot)) {
    const double most = robot.velocityLimits()[v] / kHoffArbibPeak;
    if (out.velocity[v] > most) {
      out.velocity[v] = most;
      if (lowered) lowered->push_back(robot.variableName(v));
    }
  }
  return out;
}

ReplayPeak replayPeak(const geometry::RobotModel& robot,
                      const std::vector<std::pair<double, Eigen::VectorXd>>& points) {
  ReplayPeak peak;
  double t = 0.0;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const auto& [T, q] = points[k];
    t += T;
    for (int v : controllerJoints(robot)) {
      const double ratio = kHoffArbibPeak * std::abs(q[v] - points[k - 1].second[v]) / T / robot.velocityLimits()[v];
      if (ratio > peak.ratio) peak = {ratio, v, t};
    }
  }
  return peak;
}

void writePos(const std::filesystem::path& file, const geometry::RobotModel& robot,
              const std::vector<std::pair<double, Eigen::VectorXd>>& points) {
  const std::vector<int> joints = controllerJoints(robot);
  std::ostringstream out;
  out << std::setprecision(12);
  double t = 0.0;
  for (const auto& [dt, q] : points) {
    t += dt;
    out << t;
    for (int v : joints) out << ' ' << q[v];
    out << '\n';
  }
  geometry::writeFileAtomically(file, out.str());
}

namespace {

std::vector<int> handVariables(const geometry::RobotModel& robot) {
  std::vector<int> variables;
  for (const auto& arm : robot.arms()) {
    if (!arm.hand) continue;
    const auto& hand = robot.groups()[*arm.hand].variables;
    variables.insert(variables.end(), hand.begin(), hand.end());
  }
  return variables;
}

bool moves(const std::vector<Eigen::VectorXd>& path, const std::vector<int>& variables) {
  for (const auto& q : path)
    for (int v : variables)
      if (std::abs(q[v] - path.front()[v]) > 1e-12) return true;
  return false;
}

}  // namespace

std::vector<PlayedStep> playedSteps(const geometry::RobotModel& robot, const planning::Plan& plan) {
  const std::vector<int> body = controllerJoints(robot), hands = handVariables(robot);
  std::vector<PlayedStep> played;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const planning::PlanStep& step = plan.steps[i];
    // The hands first, where the step starts: a transit that opens the hand on its way opens it
    // before it goes, so the hand has its width where the next approach begins.
    const Eigen::VectorXd& end = step.path.back();
    if (moves(step.path, hands)) {
      planning::PlanStep hand = step;
      Eigen::VectorXd to = step.path.front();
      for (int v : hands) to[v] = end[v];
      hand.path = {step.path.front(), to};
      played.push_back({i, false, std::move(hand)});
    }
    if (moves(step.path, body)) {
      planning::PlanStep motion = step;
      for (auto& q : motion.path)
        for (int v : hands) q[v] = end[v];
      played.push_back({i, true, std::move(motion)});
    }
  }
  return played;
}

namespace {

std::string patternName(const PlayedStep& s) {
  std::ostringstream name;
  name << "step_" << std::setw(2) << std::setfill('0') << s.plan_step << "_" << planning::toString(s.step.kind);
  return name.str();
}

// One hand's command in a hand step: the hand group's name and its opening in mm (two fingers
// of q metres each) at the step's end, and whether it opens.
struct HandCommand {
  std::string hand;
  double width_mm;
  bool opens;
};
std::vector<HandCommand> handCommands(const geometry::RobotModel& robot, const planning::PlanStep& step) {
  std::vector<HandCommand> commands;
  for (const auto& arm : robot.arms()) {
    if (!arm.hand) continue;
    const auto& hand = robot.groups()[*arm.hand];
    const double before = step.path.front()[hand.variables.front()], after = step.path.back()[hand.variables.front()];
    if (std::abs(after - before) > 1e-12) commands.push_back({hand.name, 2000 * after, after > before});
  }
  return commands;
}

// A hand command as a call of the robot's Python console (hironx_ros_bridge / nextage_ros_bridge).
std::string handCall(const geometry::RobotModel& robot, const HandCommand& c, double seconds) {
  std::ostringstream call;
  call << std::setprecision(6);
  const auto& controller = robot.description().controller;
  if (controller && controller->hands == geometry::RobotDescription::HandCalls::kGripper) {
    // NEXTAGE OPEN's grippers open and close through the controller's digital outputs.
    call << "robot._hands.gripper_" << c.hand.substr(0, 1) << (c.opens ? "_open()" : "_close()") << "; time.sleep("
         << seconds << ")";
  } else {
    call << "robot.setHandWidth('" << c.hand << "', " << c.width_mm << ", " << seconds
         << "); robot.seq_svc.waitInterpolationOfGroup('" << c.hand << "')";
  }
  return call.str();
}

// play.py: the played steps in order, for the robot's Python console. Before each pattern it
// reads where the robot is and refuses to go on unless it is at the pattern's first line.
std::string playScript(const geometry::RobotModel& robot, const std::vector<PlayedStep>& played,
                       const std::vector<double>& seconds) {
  std::ostringstream py;
  py << std::setprecision(6);
  py << "# Written by `cellplan execute --export-pos`: plays the plan on the real robot through hrpsys.\n"
        "# In the robot's Python console (hironx_ros_bridge / nextage_ros_bridge, `robot` the connected client),\n"
        "# with the robot at the plan's start (dry-run the plan first, keep a hand on the emergency stop):\n"
        "#   import sys; sys.path.insert(0, '/path/to/this/folder'); import play; play.play(robot)\n"
        "# Each .pos pattern holds the 15 body joints every controller cycle; the hands are the calls between them.\n"
        "import math, os, time\n\n"
        "FOLDER = os.path.dirname(os.path.abspath(__file__))\n"
        "BODY_JOINTS = 15\n"
        "AT_START_RAD = 0.01  # the robot must be this close to a pattern's first line before it is loaded\n\n"
        "def _first_line(pattern):\n"
        "    with open(os.path.join(FOLDER, pattern + '.pos')) as f:\n"
        "        return [float(x) for x in f.readline().split()[1:]]\n\n"
        "def _check_at_start(robot, pattern):\n"
        "    now = [math.radians(a) for a in robot.getJointAngles()[:BODY_JOINTS]]\n"
        "    far = max(abs(a - b) for a, b in zip(now, _first_line(pattern)))\n"
        "    if far > AT_START_RAD:\n"
        "        raise RuntimeError('%s: the robot is %.3f rad from where the pattern starts: not played' % (pattern, "
        "far))\n\n"
        "def play(robot, reach_first_s=0.2, first=0):\n"
        "    \"\"\"Plays the steps from `first` on (a plan step's number, to resume after a stop).\"\"\"\n";
  for (std::size_t k = 0; k < played.size(); ++k) {
    const PlayedStep& s = played[k];
    py << "    if first <= " << s.plan_step << ":  # step " << s.plan_step << " (" << planning::toString(s.step.kind)
       << "), " << seconds[k] << " s\n";
    if (s.pattern) {
      const std::string name = patternName(s);
      py << "        _check_at_start(robot, '" << name << "')\n"
         << "        robot.seq_svc.loadPattern(os.path.join(FOLDER, '" << name << "'), reach_first_s)\n"
         << "        robot.seq_svc.waitInterpolation()\n";
    } else {
      for (const HandCommand& c : handCommands(robot, s.step))
        py << "        " << handCall(robot, c, seconds[k]) << "\n";
    }
  }
  return py.str();
}

}  // namespace

PosExport writePosFiles(const std::filesystem::path& folder, const MotionChecker& checker, const planning::Plan& plan,
                        const TimingLimits& limits) {
  const geometry::RobotModel& robot = checker.robot();
  const double cycle = controllerCycle(robot);
  PosExport result;
  const TimingLimits timing = patternLimits(robot, limits, &result.lowered);
  // Checked as played: the hands apart from the body, each pattern line by line.
  const std::vector<PlayedStep> played = playedSteps(robot, plan);
  planning::Plan as_played = plan;
  as_played.steps.clear();
  for (const auto& s : played) as_played.steps.push_back(s.step);
  checkPlan(checker, as_played, timing, patternSampling(cycle));
  writeTrajectory(folder / "trajectory.json", checker, plan, timing);
  std::ostringstream order;
  order << "# played in this order (play.py plays it): step, what, its file or hand commands, seconds\n";
  std::vector<double> seconds;
  for (const auto& s : played) {
    const auto points = patternPoints(parameterize(s.step.path, timing), cycle);
    seconds.push_back(cycle * static_cast<double>(points.size() - 1));
    result.motion_s += seconds.back();
    order << s.plan_step << (s.pattern ? " pattern " + patternName(s) : " hands");
    if (!s.pattern)
      for (const HandCommand& c : handCommands(robot, s.step)) order << " " << c.hand << "=" << c.width_mm << "mm";
    order << " " << seconds.back() << "\n";
    if (!s.pattern) continue;
    const ReplayPeak peak = replayPeak(robot, points);
    if (peak.ratio > 1.0 + 1e-9) {  // cannot happen with patternLimits: the guard on what is written
      std::ostringstream why;
      why << "step " << s.plan_step << ": replayed by hrpsys line to line at rest, "
          << robot.variableName(peak.variable) << " would peak at "
          << peak.ratio * robot.velocityLimits()[peak.variable] << " rad/s, over its "
          << robot.velocityLimits()[peak.variable] << " rad/s, at t = " << peak.time << " s";
      throw ControllerError(ControllerError::kLimit, why.str());
    }
    writePos(folder / (patternName(s) + ".pos"), robot, points);
    ++result.patterns;
  }
  geometry::writeFileAtomically(folder / "sequence.txt", order.str());
  geometry::writeFileAtomically(folder / "play.py", playScript(robot, played, seconds));
  return result;
}

PosPattern readPos(const std::filesystem::path& file, std::size_t joints) {
  std::istringstream in(geometry::readTextFile(file));
  PosPattern pattern;
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::vector<double> values;
    for (std::string field; fields >> field;) {
      try {
        std::size_t used = 0;
        values.push_back(std::stod(field, &used));
        if (used != field.size()) throw std::invalid_argument(field);
      } catch (const std::exception&) {
        throw geometry::InputError(file.string() + ":" + std::to_string(number) + ": '" + field + "' is not a number");
      }
    }
    if (values.size() != joints + 1) {
      throw geometry::InputError(file.string() + ":" + std::to_string(number) + ": " + std::to_string(values.size()) +
                                 " numbers, expected time and " + std::to_string(joints) + " joint angles");
    }
    // A repeated time is no pause for hrpsys but a move of at least 1 s (calc_interpolation_time).
    if (!pattern.times.empty() && values[0] <= pattern.times.back()) {
      throw geometry::InputError(file.string() + ":" + std::to_string(number) + ": time goes back or stands still");
    }
    pattern.times.push_back(values[0]);
    pattern.angles.push_back(Eigen::Map<const Eigen::VectorXd>(values.data() + 1, static_cast<Eigen::Index>(joints)));
  }
  if (pattern.times.empty()) throw geometry::InputError(file.string() + ": no time points");
  return pattern;
}

}  // namespace cellplan::execution

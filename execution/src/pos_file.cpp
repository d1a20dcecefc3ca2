#include "execution/pos_file.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "geometry/errors.h"
#include "execution/trajectory_io.h"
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

void writePos(const std::filesystem::path& file, const geometry::RobotModel& robot, const TimedPath& path, double dt) {
  const std::vector<int> joints = controllerJoints(robot);
  std::ostringstream out;
  out << std::setprecision(12);
  for (const auto& [t, q] : path.sample(dt)) {
    out << t;
    for (int v : joints) out << ' ' << q[v];
    out << '\n';
  }
  geometry::writeFileAtomically(file, out.str());
}

double writePosFiles(const std::filesystem::path& folder, const MotionChecker& checker, const planning::Plan& plan,
                     const TimingLimits& limits, double dt) {
  const geometry::RobotModel& robot = checker.robot();
  writeTrajectory(folder / "trajectory.json", checker, plan, limits, dt);  // checks the plan first
  std::ostringstream order;
  order << "# step file duration_s hand_commands\n";
  double total = 0.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const auto& step = plan.steps[i];
    const auto timed = parameterize(step.path, limits);
    std::ostringstream name;
    name << "step_" << std::setw(2) << std::setfill('0') << i << "_" << planning::toString(step.kind);
    writePos(folder / (name.str() + ".pos"), robot, timed, dt);
    order << i << " " << name.str() << " " << timed.duration();
    for (const auto& arm : robot.arms()) {
      if (!arm.hand) continue;
      const auto& hand = robot.groups()[*arm.hand];
      const double before = step.path.front()[hand.variables.front()], after = step.path.back()[hand.variables.front()];
      if (std::abs(after - before) > 1e-9) order << " " << hand.name << "=" << 2000 * after << "mm";
    }
    order << "\n";
    total += timed.duration();
  }
  geometry::writeFileAtomically(folder / "sequence.txt", order.str());
  return total;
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
    if (!pattern.times.empty() && values[0] < pattern.times.back()) {
      throw geometry::InputError(file.string() + ":" + std::to_string(number) + ": time goes back");
    }
    pattern.times.push_back(values[0]);
    pattern.angles.push_back(Eigen::Map<const Eigen::VectorXd>(values.data() + 1, static_cast<Eigen::Index>(joints)));
  }
  if (pattern.times.empty()) throw geometry::InputError(file.string() + ": no time points");
  return pattern;
}

}  // namespace cellplan::execution

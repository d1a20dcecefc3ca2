#include "configuration_input.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"

namespace cellplan::app {

using geometry::InputError;

std::string siblingProgram(const std::string& name) {
  char buffer[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) return name;  // then found on the PATH, if at all
  buffer[n] = '\0';
  return (std::filesystem::path(buffer).parent_path() / name).string();
}

std::string defaultRecordingPath() { return std::string(CELLPLAN_DATASETS_DIR) + "/recordings/paper_cell"; }
std::string defaultCellConfigPath() { return std::string(CELLPLAN_DATASETS_DIR) + "/cells/paper_cell/cell.yaml"; }
std::string defaultCellScenePath() { return std::string(CELLPLAN_DATASETS_DIR) + "/cells/paper_cell/scene.json"; }
std::string defaultTaskPath() { return std::string(CELLPLAN_DATASETS_DIR) + "/tasks/task1_right_cage_to_table.json"; }

namespace {

std::filesystem::path robotsDir() {
  const char* env = std::getenv("CELLPLAN_DATASETS");
  return std::filesystem::path(env ? env : CELLPLAN_DATASETS_DIR) / "robots";
}

}  // namespace

std::string defaultRobotPath() { return (robotsDir() / "hironx/hironx.robot.json").string(); }

std::string robotPathNamed(const std::string& name) {
  std::vector<std::string> known;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(robotsDir(), ec)) {
    const std::string folder = entry.path().filename().string();
    if (std::filesystem::is_regular_file(entry.path() / (folder + ".robot.json"))) known.push_back(folder);
  }
  std::sort(known.begin(), known.end());
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError("robot '" + geometry::printable(name, 60) + "' is not one of the known robots (" + list + ", in " +
                     robotsDir().string() + ")");
  }
  return (robotsDir() / name / (name + ".robot.json")).string();
}

namespace {

double parseNumber(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    throw InputError(what + ": '" + text + "' is not a finite number");
  }
}

}  // namespace

Eigen::VectorXd resolveConfiguration(const geometry::RobotModel& robot, const ConfigurationInput& input) {
  const double unit = input.degrees ? std::numbers::pi / 180.0 : 1.0;
  Eigen::VectorXd q;
  if (!input.q.empty()) {
    if (static_cast<int>(input.q.size()) != robot.variableCount()) {
      throw InputError("--q needs " + std::to_string(robot.variableCount()) + " values, got " +
                       std::to_string(input.q.size()));
    }
    for (double v : input.q) geometry::finiteIn(v, -1e6, 1e6, "--q");
    q = Eigen::Map<const Eigen::VectorXd>(input.q.data(), robot.variableCount()) * unit;
  } else if (!input.pose.empty()) {
    q = robot.namedPose(input.pose);
  } else {
    q = robot.defaultConfiguration();
  }
  for (const auto& assignment : input.set) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos) throw InputError("--set '" + assignment + "': expected NAME=VALUE");
    const std::string name = assignment.substr(0, eq);
    std::vector<double> values;
    std::stringstream list(assignment.substr(eq + 1));
    for (std::string item; std::getline(list, item, ',');) values.push_back(parseNumber(item, "--set " + name) * unit);
    if (const auto* group = robot.findGroup(name)) {
      if (values.size() != group->variables.size()) {
        throw InputError("--set " + name + ": group has " + std::to_string(group->variables.size()) + " joints, got " +
                         std::to_string(values.size()) + " values");
      }
      for (std::size_t i = 0; i < values.size(); ++i) q[group->variables[i]] = values[i];
      continue;
    }
    const auto& joint = robot.joint(robot.jointNamed(name));
    if (!joint.variable) throw InputError("--set " + name + ": joint is fixed or a mimic joint");
    if (values.size() != 1) throw InputError("--set " + name + ": expected one value");
    q[*joint.variable] = values[0];
  }
  if (auto violation = robot.limitViolation(q, 1e-9)) throw InputError("configuration: " + *violation);
  return q;
}

std::string formatPose(const geometry::Pose& T, bool degrees) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d rpy = geometry::rpyFromRotation(T.linear()) * (degrees ? 180.0 / std::numbers::pi : 1.0);
  std::ostringstream out;
  out << std::fixed << std::setprecision(5) << "xyz [" << p.x() << " " << p.y() << " " << p.z() << "] m, rpy ["
      << rpy.x() << " " << rpy.y() << " " << rpy.z() << "] " << (degrees ? "deg" : "rad");
  return out.str();
}

void addUnknownOption(CLI::App& cmd, std::string& unknown) {
  cmd.add_option("--unknown", unknown,
                 "obstacle: the space no view observed is an obstacle for planning (the safe default); free: it is not")
      ->check(CLI::IsMember({"obstacle", "free"}))
      ->capture_default_str();
}

void addBagTopicOptions(CLI::App& cmd, std::string& depth_topic, std::string& info_topic) {
  cmd.add_option("--depth-topic", depth_topic, "a bag's depth image topic (sensor_msgs/Image), when it has several");
  cmd.add_option("--info-topic", info_topic,
                 "a bag's camera_info topic, when it has several and none beside the depth");
}

CLI::Validator finiteNumberIn(double lo, double hi) {
  std::ostringstream range;
  range << "in [" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number";
          return geometry::outOfRange(v, lo, hi).value_or("");
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
      },
      range.str());
}

CLI::Validator outputFile() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          geometry::checkOutputFile(text, "output file");
          return {};
        } catch (const geometry::InputError& e) {
          return e.what();
        }
      },
      "FILE to write");
}

}  // namespace cellplan::app

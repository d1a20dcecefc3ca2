#include "cell_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::app {

namespace fs = std::filesystem;

namespace {

// A ROS name as roscpp takes it: a graph resource name of letters, digits, '_' and '/'.
std::string rosName(const fs::path& file, const std::string& key, const YAML::Node& n) {
  const std::string name = n.as<std::string>();
  const bool ok =
      !name.empty() && name.size() <= 256 && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '/') &&
      std::all_of(name.begin(), name.end(),
                  [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'; });
  if (!ok)
    throw geometry::InputError(file.string() + ": " + key + " '" + geometry::printable(name, 60) +
                               "' is not a ROS name");
  return name;
}

void readRosNames(const fs::path& file, const YAML::Node& ros, CellSettings& s) {
  if (!ros.IsMap()) throw geometry::InputError(file.string() + ": 'ros' must be a map (actions, hands, joint_states)");
  for (const auto& item : ros) {
    const std::string key = item.first.as<std::string>();
    if (key == "joint_states") {
      s.ros.joint_states = rosName(file, "ros.joint_states", item.second);
    } else if (key == "actions" || key == "hands") {
      if (!item.second.IsMap())
        throw geometry::InputError(file.string() + ": 'ros." + key + "' must map names to ROS names");
      auto& names = key == "actions" ? s.ros.actions : s.ros.hands;
      for (const auto& n : item.second)
        names[n.first.as<std::string>()] = rosName(file, "ros." + key + "." + n.first.as<std::string>(), n.second);
    } else {
      throw geometry::InputError(file.string() + ": unknown setting 'ros." + geometry::printable(key, 60) + "'");
    }
  }
}

}  // namespace

CellSettings readCellSettings(const fs::path& file) {
  geometry::checkInputFile(file, 1u << 20);  // a cell's settings are a few hundred bytes
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": not valid YAML (" + geometry::printable(e.what()) + ")");
  }
  if (!root.IsMap()) throw geometry::InputError(file.string() + ": expected a map of settings");
  static const std::set<std::string> known{"dataset",    "task",    "datasets", "tasks",      "target",  "out",
                                           "time_scale", "seed",    "robot_at", "controller", "planner", "limits",
                                           "format",     "version", "note",     "ros",        "robot"};
  const auto path = [&](const YAML::Node& n) {
    return (file.parent_path() / n.as<std::string>()).lexically_normal().string();
  };
  CellSettings s;
  try {
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      if (!known.count(key))
        throw geometry::InputError(file.string() + ": unknown setting '" + geometry::printable(key, 60) + "'");
    }
    if (root["dataset"]) s.dataset = path(root["dataset"]);
    if (root["task"]) s.task = path(root["task"]);
    if (root["datasets"]) s.datasets = path(root["datasets"]);
    if (const YAML::Node t = root["tasks"]) {
      if (!t.IsMap()) throw geometry::InputError(file.string() + ": 'tasks' must map recording names to task files");
      for (const auto& item : t) s.tasks[item.first.as<std::string>()] = path(item.second);
    }
    if (root["out"]) s.out = path(root["out"]);
    if (root["target"]) s.target = root["target"].as<std::string>();
    const auto number = [&](const YAML::Node& n, const std::string& key, geometry::NumberRange range) {
      return geometry::finiteIn(n.as<double>(), range, file.string() + ": " + key);
    };
    if (root["time_scale"]) s.time_scale = number(root["time_scale"], "time_scale", kTimeScaleRange);
    if (root["seed"]) s.seed = root["seed"].as<std::uint64_t>();
    if (root["robot_at"]) s.robot_at = root["robot_at"].as<std::string>();
    if (root["robot"]) {
      s.robot = root["robot"].as<std::string>();
      try {
        robotPathNamed(*s.robot);  // refused here, naming the file, before any stage runs
      } catch (const geometry::InputError& e) {
        throw geometry::InputError(file.string() + ": " + e.what());
      }
    }
    if (root["controller"]) s.controller = root["controller"].as<std::string>();
    if (const YAML::Node p = root["planner"]) {
      if (p["seed"]) s.seed = p["seed"].as<std::uint64_t>();
      if (p["time_limit"]) s.time_limit = number(p["time_limit"], "planner.time_limit", kTimeLimitRange);
    }
    if (const YAML::Node l = root["limits"]) {
      if (l["safety_factor"]) s.safety_factor = number(l["safety_factor"], "limits.safety_factor", kSafetyFactorRange);
      if (l["max_velocity"]) s.max_velocity = number(l["max_velocity"], "limits.max_velocity", kMaxVelocityRange);
    }
    if (const YAML::Node r = root["ros"]) readRosNames(file, r, s);
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": a setting has the wrong type (" + geometry::printable(e.what()) +
                               ")");
  }
  return s;
}

}  // namespace cellplan::app

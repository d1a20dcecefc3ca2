#include "cell_config.h"

#include <yaml-cpp/yaml.h>

#include <set>

#include "geometry/errors.h"
#include "configuration_input.h"
#include "geometry/file_io.h"

namespace cellplan::app {

namespace fs = std::filesystem;

CellSettings readCellSettings(const fs::path& file) {
  geometry::checkInputFile(file, 1u << 20);  // a cell's settings are a few hundred bytes
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": not valid YAML (" + geometry::printable(e.what()) + ")");
  }
  if (!root.IsMap()) throw geometry::InputError(file.string() + ": expected a map of settings");
  static const std::set<std::string> known{"dataset", "task",       "datasets", "tasks",    "target",
                                           "out",     "time_scale", "seed",     "robot_at", "controller",
                                           "planner", "limits",     "format",   "version",  "note",
                                           "robot"};
  const auto path = [&](const YAML::Node& n) {
    return (file.parent_path() / n.as<std::string>()).lexically_normal().string();
  };
  CellSettings s;
  try {
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      if (!known.count(key)) throw geometry::InputError(file.string() + ": unknown setting '" + geometry::printable(key, 60) + "'");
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
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": a setting has the wrong type (" + geometry::printable(e.what()) + ")");
  }
  return s;
}

}  // namespace cellplan::app

#include "cell_config.h"

#include <yaml-cpp/yaml.h>

#include <set>

#include "geometry/errors.h"

namespace cellplan::app {

namespace fs = std::filesystem;

CellSettings readCellSettings(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": not valid YAML (" + std::string(e.what()) + ")");
  }
  if (!root.IsMap()) throw geometry::InputError(file.string() + ": expected a map of settings");
  static const std::set<std::string> known{"dataset", "task",       "datasets", "tasks",    "target",
                                           "out",     "time_scale", "seed",     "robot_at", "controller",
                                           "planner", "limits",     "format",   "version",  "note"};
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key)) throw geometry::InputError(file.string() + ": unknown setting '" + key + "'");
  }
  const auto path = [&](const YAML::Node& n) {
    return (file.parent_path() / n.as<std::string>()).lexically_normal().string();
  };
  CellSettings s;
  try {
    if (root["dataset"]) s.dataset = path(root["dataset"]);
    if (root["task"]) s.task = path(root["task"]);
    if (root["datasets"]) s.datasets = path(root["datasets"]);
    if (const YAML::Node t = root["tasks"]) {
      if (!t.IsMap()) throw geometry::InputError(file.string() + ": 'tasks' must map recording names to task files");
      for (const auto& item : t) s.tasks[item.first.as<std::string>()] = path(item.second);
    }
    if (root["out"]) s.out = path(root["out"]);
    if (root["target"]) s.target = root["target"].as<std::string>();
    if (root["time_scale"]) s.time_scale = root["time_scale"].as<double>();
    if (root["seed"]) s.seed = root["seed"].as<std::uint64_t>();
    if (root["robot_at"]) s.robot_at = root["robot_at"].as<std::string>();
    if (root["controller"]) s.controller = root["controller"].as<std::string>();
    if (const YAML::Node p = root["planner"]) {
      if (p["seed"]) s.seed = p["seed"].as<std::uint64_t>();
      if (p["time_limit"]) s.time_limit = p["time_limit"].as<double>();
    }
    if (const YAML::Node l = root["limits"]) {
      if (l["safety_factor"]) s.safety_factor = l["safety_factor"].as<double>();
      if (l["max_velocity"]) s.max_velocity = l["max_velocity"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw geometry::InputError(file.string() + ": a setting has the wrong type (" + std::string(e.what()) + ")");
  }
  return s;
}

}  // namespace cellplan::app

#include "planning/task.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/errors.h"

namespace cellplan::planning {
namespace {

using geometry::InputError;
using nlohmann::json;

Eigen::Vector3d vec3(const json& j, const char* what) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    throw InputError(std::string(what) + " needs 3 finite numbers");
  }
  return {v[0], v[1], v[2]};
}

geometry::Pose pose(const json& j, const char* what) {
  return geometry::poseFromXyzRpy(vec3(j.at("xyz"), what), vec3(j.at("rpy"), what));
}

Eigen::Vector3d faceDown(const std::string& axis) {
  // The same names as the command line's target spec.
  return *parsePlacementTarget("surface=s,x=0,y=0,down=" + axis).face_down;
}

}  // namespace

Task readTask(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open task");
  const std::filesystem::path dir = file.parent_path();
  std::string where;
  try {
    const json j = json::parse(in);
    if (j.value("format", "") != "cellplan.task" || j.value("version", 0) != 1) {
      throw InputError("expected \"format\": \"cellplan.task\", \"version\": 1");
    }
    Task task;
    task.source = file;
    task.name = j.value("name", file.stem().string());
    where = "scene: ";
    task.scene = dir / j.at("scene").get<std::string>();
    where = "robot: ";
    task.robot = dir / j.at("robot").get<std::string>();
    where = "object: ";
    const json& object = j.at("object");
    task.object_mesh = dir / object.at("mesh").get<std::string>();
    task.object.scale = object.value("scale", 1.0);
    if (object.contains("mass")) task.object.mass = object["mass"].get<double>();
    where = "initial_pose: ";
    task.initial_pose = pose(j.at("initial_pose"), "initial_pose");
    where = "target: ";
    const json& target = j.at("target");
    if (target.contains("xyz")) {
      task.target_pose = pose(target, "target");
    } else {
      PlacementTarget t;
      t.surface = target.at("surface").get<std::string>();
      const auto point = target.at("point").get<std::vector<double>>();
      if (point.size() != 2) throw InputError("point needs [x, y]");
      t.point = {point[0], point[1]};
      if (target.contains("yaw")) t.yaw = target["yaw"].get<double>();
      if (target.contains("face_down")) t.face_down = faceDown(target["face_down"].get<std::string>());
      task.target = t;
    }
    where = "options: ";
    const json options = j.value("options", json::object());
    task.options.seed = options.value("seed", std::uint64_t{1});
    task.options.time_limit = options.value("time_limit", 10.0);
    task.options.styles = options.value("styles", std::vector<std::string>{});
    return task;
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + where + e.what());
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + where + e.what());
  }
}

}  // namespace cellplan::planning

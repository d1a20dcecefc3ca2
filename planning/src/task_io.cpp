#include <cmath>
#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "planning/task.h"

namespace cellplan::planning {
namespace {

using geometry::InputError;
using nlohmann::json;

// Three finite numbers, each within [-bound, bound].
Eigen::Vector3d vec3(const json& j, const std::string& what, double bound) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 3) throw InputError(what + " needs 3 finite numbers");
  for (double x : v) geometry::finiteIn(x, -bound, bound, what);
  return {v[0], v[1], v[2]};
}

// A pose in the cell: a position within its scale, angles in radians (a few turns at most).
geometry::Pose pose(const json& j, const std::string& what) {
  return geometry::poseFromXyzRpy(vec3(j.at("xyz"), what + ".xyz", geometry::kCellScale),
                                  vec3(j.at("rpy"), what + ".rpy", 100.0));
}

double number(const json& j, const std::string& what, geometry::NumberRange range) {
  return geometry::finiteIn(j.get<double>(), range, what);
}

Eigen::Vector3d faceDown(const std::string& axis) {
  // The same names as the command line's target spec.
  return *parsePlacementTarget("surface=s,x=0,y=0,down=" + axis).face_down;
}

}  // namespace

Task readTask(const std::filesystem::path& file) {
  const std::string text = geometry::readJsonText(file);
  const std::filesystem::path dir = file.parent_path();
  std::string where;
  try {
    const json j = json::parse(text);
    if (!j.is_object() || j.value("format", "") != "cellplan.task" || j.value("version", 0) != 1) {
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
    if (object.contains("scale")) task.object.scale = number(object["scale"], "scale", {1e-6, 1e3});
    if (object.contains("mass")) task.object.mass = number(object["mass"], "mass (kg)", {1e-4, 100});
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
      for (double x : point) geometry::finiteIn(x, -geometry::kCellScale, geometry::kCellScale, "point");
      t.point = {point[0], point[1]};
      if (target.contains("yaw")) t.yaw = number(target["yaw"], "yaw", {-100, 100});
      if (target.contains("face_down")) t.face_down = faceDown(target["face_down"].get<std::string>());
      task.target = t;
    }
    where = "options: ";
    const json options = j.value("options", json::object());
    if (options.contains("seed")) {
      if (!options["seed"].is_number_unsigned()) throw InputError("seed must be a whole number, 0 or more");
      task.options.seed = options["seed"].get<std::uint64_t>();
    }
    if (options.contains("time_limit"))
      task.options.time_limit = number(options["time_limit"], "time_limit (s)", kPlannerTimeLimit);
    task.options.styles = options.value("styles", std::vector<std::string>{});
    if (options.contains("hands")) task.options.hands = parseHands(options["hands"].get<std::string>());
    return task;
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + where + geometry::printable(e.what()));
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + where + e.what());
  }
}

}  // namespace cellplan::planning

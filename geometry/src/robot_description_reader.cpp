// The robot description file (format "cellplan.robot"): a URDF plus groups, arms, named poses
// and the self-collision matrix file, all paths relative to the description file.

#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "geometry/robot_loader.h"
#include "geometry/self_collision.h"

namespace cellplan::geometry {
namespace {

using nlohmann::json;

json readJson(const std::filesystem::path& file) {
  const std::string text = readJsonText(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": malformed JSON: " + printable(e.what()));
  }
}

void requireFormat(const std::filesystem::path& file, const json& j, const std::string& format) {
  if (j.value("format", "") != format) {
    throw InputError(file.string() + ": expected \"format\": \"" + format + "\"");
  }
  if (j.value("version", 0) != 1) throw InputError(file.string() + ": unsupported version (expected 1)");
}

// "controller": {"cycle_s": 0.005, "hands": "width" | "gripper"}.
RobotDescription::Controller readController(const std::filesystem::path& file, const json& c) {
  RobotDescription::Controller controller;
  for (const auto& [key, value] : c.items()) {
    if (key != "cycle_s" && key != "hands" && key != "note")
      throw InputError(file.string() + ": controller: unknown setting '" + printable(key, 60) + "'");
  }
  controller.cycle_s = finiteIn(c.at("cycle_s").get<double>(), 1e-4, 0.1, file.string() + ": controller.cycle_s (s)");
  const std::string hands = c.value("hands", "width");
  if (hands == "gripper") {
    controller.hands = RobotDescription::HandCalls::kGripper;
  } else if (hands != "width") {
    throw InputError(file.string() + ": controller.hands: '" + printable(hands, 60) + "' is neither width nor gripper");
  }
  return controller;
}

// "payload": {"arm_kg": 1.5, "both_kg": 3.0, "note": "..."}: what one arm and both arms carry.
RobotDescription::Payload readPayload(const std::filesystem::path& file, const json& p) {
  for (const auto& [key, value] : p.items()) {
    if (key != "arm_kg" && key != "both_kg" && key != "note")
      throw InputError(file.string() + ": payload: unknown setting '" + printable(key, 60) + "'");
  }
  RobotDescription::Payload payload;
  payload.arm_kg = finiteIn(p.at("arm_kg").get<double>(), 1e-3, 1e3, file.string() + ": payload.arm_kg");
  payload.both_kg = finiteIn(p.at("both_kg").get<double>(), payload.arm_kg, 2e3,
                             file.string() + ": payload.both_kg (at least arm_kg)");
  return payload;
}

}  // namespace

RobotDescription readRobotDescription(const std::filesystem::path& file, SelfCollisionMatrixUse matrix_use) {
  if (file.extension() == ".urdf") return readUrdf(file);
  const json j = readJson(file);
  requireFormat(file, j, "cellplan.robot");
  const std::filesystem::path dir = file.parent_path();
  try {
    RobotDescription d = readUrdf(dir / j.at("urdf").get<std::string>());
    for (const auto& g : j.value("groups", json::array())) {
      d.groups.push_back({g.at("name").get<std::string>(), g.at("joints").get<std::vector<std::string>>()});
    }
    for (const auto& a : j.value("arms", json::array())) {
      d.arms.push_back({a.at("name").get<std::string>(), a.at("group").get<std::string>(),
                        a.at("tcp_link").get<std::string>(), a.value("hand_group", "")});
    }
    for (const auto& p : j.value("named_poses", json::array())) {
      d.named_poses.push_back({p.at("name").get<std::string>(), p.at("joints").get<std::map<std::string, double>>()});
    }
    if (j.contains("controller")) d.controller = readController(file, j.at("controller"));
    if (j.contains("payload")) d.payload = readPayload(file, j.at("payload"));
    if (j.contains("self_collision") && matrix_use == SelfCollisionMatrixUse::kLoad) {
      const auto matrix_file = dir / j.at("self_collision").get<std::string>();
      const SelfCollisionMatrix matrix = readSelfCollisionMatrix(matrix_file);
      if (matrix.urdf_fingerprint != d.urdf_fingerprint) {
        throw InputError(matrix_file.string() + ": computed for another version of the URDF (fingerprint " +
                         matrix.urdf_fingerprint + ", URDF " + d.urdf_fingerprint +
                         "); recompute it with `cellplan robot self-collision --write`");
      }
      d.allowed_collisions = matrix.allowed;
    }
    d.source = file;
    return d;
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + e.what());
  }
}

std::filesystem::path selfCollisionMatrixPath(const std::filesystem::path& description_file) {
  const json j = readJson(description_file);
  requireFormat(description_file, j, "cellplan.robot");
  if (!j.contains("self_collision")) throw InputError(description_file.string() + ": names no \"self_collision\" file");
  return description_file.parent_path() / j.at("self_collision").get<std::string>();
}

std::shared_ptr<const RobotModel> loadRobot(const std::filesystem::path& file) {
  return std::make_shared<const RobotModel>(readRobotDescription(file));
}

}  // namespace cellplan::geometry

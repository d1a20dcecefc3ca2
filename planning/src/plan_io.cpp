#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "planning/plan.h"

namespace cellplan::planning {
namespace {

using geometry::InputError;
using nlohmann::json;

// A path in plan.json: relative to the plan's folder when it lies below it, so that a folder
// can be moved whole; absolute otherwise.
std::string armNames(const geometry::RobotModel& robot) {
  std::string names;
  for (const auto& arm : robot.arms()) names += (names.empty() ? "" : ", ") + arm.name;
  return names;
}

std::string pathText(const std::filesystem::path& file, const std::filesystem::path& path) {
  const auto folder = std::filesystem::absolute(file).parent_path();
  const auto relative = std::filesystem::absolute(path).lexically_relative(folder);
  const bool below = !relative.empty() && *relative.begin() != "..";
  return below ? relative.generic_string() : std::filesystem::absolute(path).string();
}

// The inverse: a path read from plan.json, which must name an existing file.
std::filesystem::path existingPath(const std::filesystem::path& file, const json& text, const char* what) {
  const std::filesystem::path path = text.get<std::string>();
  const auto resolved = path.is_absolute() ? path : (file.parent_path() / path).lexically_normal();
  if (!std::filesystem::is_regular_file(resolved))
    throw InputError(std::string("its ") + what + " " + resolved.string() +
                     " is not there (the plan is checked against it)");
  return resolved;
}

Eigen::Vector3d finite3(const json& j, const char* what) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw InputError(std::string(what) + ": expected 3 finite numbers");
  return {v[0], v[1], v[2]};
}

constexpr StepKind kKinds[] = {StepKind::kTransit, StepKind::kTransfer, StepKind::kApproach, StepKind::kRetreat,
                               StepKind::kGrasp,   StepKind::kRelease,  StepKind::kHandover};

StepKind parseKind(const std::string& text) {
  for (StepKind k : kKinds) {
    if (toString(k) == text) return k;
  }
  throw InputError("unknown step kind '" + text + "' (transit, transfer, approach, retreat, grasp, release, handover)");
}

}  // namespace

std::string_view toString(StepKind kind) {
  switch (kind) {
    case StepKind::kTransit:
      return "transit";
    case StepKind::kTransfer:
      return "transfer";
    case StepKind::kApproach:
      return "approach";
    case StepKind::kRetreat:
      return "retreat";
    case StepKind::kGrasp:
      return "grasp";
    case StepKind::kRelease:
      return "release";
    case StepKind::kHandover:
      return "handover";
  }
  return "?";
}

Plan readPlan(const std::filesystem::path& file, const geometry::RobotModel& robot) {
  const std::string text = geometry::readJsonText(file);  // a file, of a sane size and depth
  std::string where;
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "cellplan.plan" || j.value("version", 0) != 1) {
      throw InputError("expected \"format\": \"cellplan.plan\", \"version\": 1");
    }
    // A plan is made for one robot's kinematics: HiroNX's and NEXTAGE OPEN's share every joint
    // name, but their hands are 7 mm apart.
    if (j.contains("robot") && j["robot"].get<std::string>() != robot.name()) {
      throw InputError("made for the robot '" + geometry::printable(j["robot"].get<std::string>(), 60) + "', not '" +
                       robot.name() + "' (--robot gives the robot)");
    }
    const auto names = j.at("joint_names").get<std::vector<std::string>>();
    if (static_cast<int>(names.size()) != robot.variableCount()) {
      throw InputError("joint_names has " + std::to_string(names.size()) + " joints, robot '" + robot.name() + "' " +
                       std::to_string(robot.variableCount()));
    }
    for (int v = 0; v < robot.variableCount(); ++v) {
      if (names[static_cast<std::size_t>(v)] != robot.variableName(v)) {
        throw InputError("joint_names[" + std::to_string(v) + "] is '" + names[static_cast<std::size_t>(v)] +
                         "', the robot's is '" + robot.variableName(v) + "'");
      }
    }
    Plan plan;
    plan.style = j.value("style", "");
    if (j.contains("scene") && !j["scene"].is_null()) plan.scene = existingPath(file, j["scene"], "scene");
    if (j.contains("object") && !j["object"].is_null()) {
      where = "object: ";
      const json& o = j["object"];
      Plan::Object object;
      object.mesh = existingPath(file, o.at("mesh"), "object mesh");
      object.scale = o.value("scale", 1.0);
      if (!std::isfinite(object.scale) || object.scale <= 0) throw InputError("scale must be a positive number");
      const json& pose = o.at("initial_pose");
      object.initial = geometry::poseFromXyzRpy(finite3(pose.at("xyz"), "initial_pose.xyz"),
                                                finite3(pose.at("rpy"), "initial_pose.rpy"));
      plan.object = object;
      where.clear();
    }
    const json stats = j.value("stats", json::object());  // a named copy: items() refers into it
    for (const auto& [name, value] : stats.items())
      if (value.is_number()) plan.stats[name] = value.get<double>();
    int index = 0;
    for (const auto& s : j.at("steps")) {
      where = "step " + std::to_string(index++) + ": ";
      PlanStep step;
      step.kind = parseKind(s.at("kind").get<std::string>());
      step.arm = s.at("arm").get<std::string>();
      if (step.arm != "both" &&
          std::none_of(robot.arms().begin(), robot.arms().end(), [&](const auto& a) { return a.name == step.arm; }))
        throw InputError("arm \"" + step.arm + "\" is none of the robot's arms (" + armNames(robot) + ") nor \"both\"");
      if (s.contains("grasp") && !s["grasp"].is_null()) step.grasp = s["grasp"].get<int>();
      if (s.contains("placement") && !s["placement"].is_null()) step.placement = s["placement"].get<int>();
      if (s.contains("other_grasp") && !s["other_grasp"].is_null()) step.other_grasp = s["other_grasp"].get<int>();
      for (const auto& point : s.at("path")) {
        const auto values = point.get<std::vector<double>>();
        if (static_cast<int>(values.size()) != robot.variableCount()) {
          throw InputError("a configuration has " + std::to_string(values.size()) + " values, not " +
                           std::to_string(robot.variableCount()));
        }
        Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(values.data(), robot.variableCount());
        if (!q.allFinite()) throw InputError("a configuration is not finite");
        if (auto violation = robot.limitViolation(q, 1e-9)) throw InputError(*violation);
        step.path.push_back(std::move(q));
      }
      if (step.path.empty()) throw InputError("empty path");
      plan.steps.push_back(std::move(step));
    }
    if (plan.steps.empty()) throw InputError("the plan has no steps");
    return plan;
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + where + e.what());
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + where + e.what());
  }
}

void writePlan(const std::filesystem::path& file, const geometry::RobotModel& robot, const Plan& plan) {
  json names = json::array();
  for (int v = 0; v < robot.variableCount(); ++v) names.push_back(robot.variableName(v));
  json j{{"format", "cellplan.plan"}, {"version", 1},         {"style", plan.style},
         {"robot", robot.name()},     {"joint_names", names}, {"steps", json::array()}};
  for (const auto& s : plan.steps) {
    json step{{"kind", std::string(toString(s.kind))}, {"arm", s.arm}, {"path", json::array()}};
    step["grasp"] = s.grasp ? json(*s.grasp) : json(nullptr);
    step["placement"] = s.placement ? json(*s.placement) : json(nullptr);
    if (s.other_grasp) step["other_grasp"] = *s.other_grasp;
    for (const auto& q : s.path) step["path"].push_back(std::vector<double>(q.data(), q.data() + q.size()));
    j["steps"].push_back(std::move(step));
  }
  if (!plan.scene.empty()) j["scene"] = pathText(file, plan.scene);
  if (plan.object) {
    const Eigen::Vector3d xyz = plan.object->initial.translation(),
                          rpy = geometry::rpyFromRotation(plan.object->initial.linear());
    j["object"] = {{"mesh", pathText(file, plan.object->mesh)},
                   {"scale", plan.object->scale},
                   {"initial_pose", {{"xyz", {xyz.x(), xyz.y(), xyz.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}}}};
  }
  j["stats"] = json::object();
  for (const auto& [name, value] : plan.stats) j["stats"][name] = value;
  geometry::writeFileAtomically(file, j.dump(1) + "\n");
}

}  // namespace cellplan::planning

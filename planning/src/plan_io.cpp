#include "planning/plan.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::planning {
namespace {

using geometry::InputError;
using nlohmann::json;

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
    case StepKind::kTransit: return "transit";
    case StepKind::kTransfer: return "transfer";
    case StepKind::kApproach: return "approach";
    case StepKind::kRetreat: return "retreat";
    case StepKind::kGrasp: return "grasp";
    case StepKind::kRelease: return "release";
    case StepKind::kHandover: return "handover";
  }
  return "?";
}

Plan readPlan(const std::filesystem::path& file, const geometry::RobotModel& robot) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open plan");
  std::string where;
  try {
    const json j = json::parse(in);
    if (j.value("format", "") != "cellplan.plan" || j.value("version", 0) != 1) {
      throw InputError("expected \"format\": \"cellplan.plan\", \"version\": 1");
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
    if (j.contains("scene") && !j["scene"].is_null()) {
      const std::filesystem::path scene = j["scene"].get<std::string>();
      plan.scene = scene.is_absolute() ? scene : (file.parent_path() / scene).lexically_normal();
      if (!std::filesystem::is_regular_file(plan.scene))
        throw InputError("its scene " + plan.scene.string() + " is not there (the plan is checked against it)");
    }
    const json stats = j.value("stats", json::object());  // a named copy: items() refers into it
    for (const auto& [name, value] : stats.items())
      if (value.is_number()) plan.stats[name] = value.get<double>();
    int index = 0;
    for (const auto& s : j.at("steps")) {
      where = "step " + std::to_string(index++) + ": ";
      PlanStep step;
      step.kind = parseKind(s.at("kind").get<std::string>());
      step.arm = s.value("arm", "");
      if (s.contains("grasp") && !s["grasp"].is_null()) step.grasp = s["grasp"].get<int>();
      if (s.contains("placement") && !s["placement"].is_null()) step.placement = s["placement"].get<int>();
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
  json j{{"format", "cellplan.plan"}, {"version", 1}, {"style", plan.style}, {"joint_names", names},
         {"steps", json::array()}};
  for (const auto& s : plan.steps) {
    json step{{"kind", std::string(toString(s.kind))}, {"arm", s.arm}, {"path", json::array()}};
    step["grasp"] = s.grasp ? json(*s.grasp) : json(nullptr);
    step["placement"] = s.placement ? json(*s.placement) : json(nullptr);
    for (const auto& q : s.path) step["path"].push_back(std::vector<double>(q.data(), q.data() + q.size()));
    j["steps"].push_back(std::move(step));
  }
  if (!plan.scene.empty()) {
    // Relative when the scene lies beside or below the plan, so that the folder can be moved whole.
    const auto folder = std::filesystem::absolute(file).parent_path();
    const auto relative = std::filesystem::absolute(plan.scene).lexically_relative(folder);
    const bool below = !relative.empty() && *relative.begin() != "..";
    j["scene"] = below ? relative.generic_string() : std::filesystem::absolute(plan.scene).string();
  }
  j["stats"] = json::object();
  for (const auto& [name, value] : plan.stats) j["stats"][name] = value;
  geometry::writeFileAtomically(file, j.dump(1) + "\n");
}

}  // namespace cellplan::planning

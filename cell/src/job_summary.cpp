#include "cell/job_summary.h"

#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"

namespace cellplan::cell {

namespace {

using nlohmann::json;

template <typename T>
void putIf(json& j, const char* key, const std::optional<T>& value) {
  if (value) j[key] = *value;
}

template <typename T>
void takeIf(const json& j, const char* key, std::optional<T>& value) {
  if (j.contains(key) && !j.at(key).is_null()) value = j.at(key).get<T>();
}

}  // namespace

JobSummary summarise(const std::string& job, const CellJobRequest& request, const CellJobResult& result,
                     double wall_s) {
  JobSummary s;
  s.job = job;
  s.dataset = request.dataset.string();
  s.task = request.task.source.string();
  s.exit = result.exit;
  s.reason = result.reason;
  if (result.failed_stage) s.stage = toString(*result.failed_stage);
  s.perception_s = result.perception_s, s.planning_s = result.planning_s, s.execution_s = result.execution_s;
  if (result.planned && result.planned->result.found) {
    s.style = result.planned->result.plan.style;
    s.regrasps = result.planned->result.stats.regrasps;
    s.steps = static_cast<int>(result.planned->result.plan.steps.size());
  }
  if (result.placement) {
    s.placement_error_mm = result.placement->error_mm, s.placement_error_deg = result.placement->error_deg;
    s.placement_measured_by = result.placement->measured_by;
  } else if (result.executed && result.executed->ok) {
    s.placement_measured_by = "not measured";
  }
  if (result.perceived) s.object = result.perceived->object, s.robot_placed = result.perceived->robot_placed;
  s.wall_s = wall_s;
  return s;
}

std::string toJsonLine(const JobSummary& s) {
  json j{{"format", "cellplan.job_summary"},
         {"version", 1},
         {"job", s.job},
         {"dataset", s.dataset},
         {"task", s.task},
         {"exit", s.exit},
         {"reason", s.reason},
         {"stage", s.stage},
         {"perception_s", s.perception_s},
         {"planning_s", s.planning_s},
         {"execution_s", s.execution_s},
         {"wall_s", s.wall_s}};
  putIf(j, "style", s.style);
  putIf(j, "regrasps", s.regrasps);
  putIf(j, "steps", s.steps);
  putIf(j, "placement_error_mm", s.placement_error_mm);
  putIf(j, "placement_error_deg", s.placement_error_deg);
  if (s.object) {
    j["object"] = {{"id", s.object->id},
                   {"source", s.object->source},
                   {"mass_kg", s.object->mass_kg},
                   {"mass_assumed", s.object->mass_assumed}};
  }
  putIf(j, "robot_placed", s.robot_placed);
  if (s.placement_measured_by) {
    j["placement_measured_by"] = *s.placement_measured_by;
    if (!s.placement_error_mm) j["placement_error_mm"] = j["placement_error_deg"] = nullptr;
  }
  return j.dump();
}

JobSummary parseJobSummary(const std::string& text, const std::string& where) {
  try {
    geometry::checkJsonDepth(text, where);
    const json j = json::parse(text);
    if (j.value("format", "") != "cellplan.job_summary" || j.value("version", 0) != 1)
      throw geometry::InputError(where + ": not a job summary (format cellplan.job_summary, version 1)");
    JobSummary s;
    s.job = j.at("job").get<std::string>();
    s.dataset = j.at("dataset").get<std::string>();
    s.task = j.at("task").get<std::string>();
    s.exit = j.at("exit").get<int>();
    s.reason = j.at("reason").get<std::string>();
    s.stage = j.at("stage").get<std::string>();
    s.perception_s = j.at("perception_s").get<double>();
    s.planning_s = j.at("planning_s").get<double>();
    s.execution_s = j.at("execution_s").get<double>();
    s.wall_s = j.at("wall_s").get<double>();
    takeIf(j, "style", s.style);
    takeIf(j, "regrasps", s.regrasps);
    takeIf(j, "steps", s.steps);
    takeIf(j, "placement_error_mm", s.placement_error_mm);
    takeIf(j, "placement_error_deg", s.placement_error_deg);
    takeIf(j, "placement_measured_by", s.placement_measured_by);
    takeIf(j, "robot_placed", s.robot_placed);
    if (j.contains("object")) {
      const json& o = j.at("object");
      s.object = MovedObject{o.at("id").get<std::string>(), o.at("source").get<std::string>(),
                             o.at("mass_kg").get<double>(), o.at("mass_assumed").get<bool>()};
    }
    return s;
  } catch (const json::exception& e) {
    throw geometry::InputError(where + ": not a job summary (" + geometry::printable(e.what()) + ")");
  }
}

void writeJobSummary(const std::filesystem::path& file, const JobSummary& summary) {
  geometry::writeFileAtomically(file, toJsonLine(summary) + "\n");
}

JobSummary readJobSummary(const std::filesystem::path& file) {
  return parseJobSummary(geometry::readJsonText(file), file.string());
}

}  // namespace cellplan::cell

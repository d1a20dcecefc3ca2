#include "execution/execution_events.h"

#include <nlohmann/json.hpp>

namespace cellplan::execution {

namespace {

using nlohmann::json;

json toJson(const PlanChecked& e) {
  return {{"status", "checked"},
          {"check", "passed"},
          {"steps", e.steps},
          {"cell", e.cell},
          {"collision_checks", e.collision_checks},
          {"seconds", e.seconds}};
}

json toJson(const ServosOn& e) { return {{"status", "servo on"}, {"alarm_reset", e.alarm_reset}}; }

json toJson(const StepDone& e) {
  return {{"step", e.step},
          {"kind", e.kind},
          {"arm", e.arm},
          {"status", "done"},
          {"duration_s", e.duration_s},
          {"max_error", e.max_error},
          {"resumed", e.resumed}};
}

json toJson(const StepFault& e) {
  json line{{"step", e.step},
            {"status", "fault"},
            {"code", e.code},
            {"reason", e.reason},
            {"motion_sent", e.motion_sent},
            {"stop_confirmed", e.stop_confirmed},
            {"stop", e.stop}};
  if (e.kind) line["kind"] = *e.kind;
  if (e.arm) line["arm"] = *e.arm;
  return line;
}

}  // namespace

std::string jsonLine(const ExecutionEvent& event) {
  return std::visit([](const auto& e) { return toJson(e).dump(); }, event);
}

ExecutionEvents jsonLog(std::function<void(const std::string&)> log) {
  if (!log) return {};
  return [log = std::move(log)](const ExecutionEvent& event) { log(jsonLine(event)); };
}

}  // namespace cellplan::execution

#include "execution/trajectory_io.h"

#include <nlohmann/json.hpp>

#include "execution/timed_plan.h"
#include "geometry/file_io.h"

namespace cellplan::execution {

void writeTrajectory(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                     const TimingLimits& limits, double sample_period) {
  using nlohmann::json;
  checkPlan(checker, plan, limits, sample_period);
  const geometry::RobotModel& robot = checker.robot();
  json j{{"format", "cellplan.trajectory"},
         {"version", 1},
         {"style", plan.style},
         {"sample_period", sample_period},
         {"steps", json::array()}};
  const TimedPlan timed_plan = timePlan(plan, limits);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const TimedPath& timed = timed_plan.steps[i].path;
    const auto samples = timed.sample(sample_period);  // times from the step's start
    json groups = json::object();
    for (const auto& g : robot.groups()) {
      json joints = json::array(), points = json::array();
      for (auto id : g.joints) joints.push_back(robot.joint(id).name);
      for (const auto& [t, q] : samples) {
        std::vector<double> positions;
        for (int v : g.variables) positions.push_back(q[v]);
        points.push_back({{"time_from_start", t}, {"positions", positions}});
      }
      groups[g.name] = {{"joints", joints}, {"points", points}};
    }
    j["steps"].push_back({{"step", i},
                          {"kind", std::string(planning::toString(plan.steps[i].kind))},
                          {"arm", plan.steps[i].arm},
                          {"start_time", timed_plan.steps[i].start},
                          {"duration", timed.duration()},
                          {"groups", groups}});
  }
  j["duration"] = timed_plan.duration();
  geometry::writeFileAtomically(file, j.dump() + "\n");
}

}  // namespace cellplan::execution

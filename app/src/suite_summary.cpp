#include "suite_summary.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace cellplan::app {

using nlohmann::json;

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double at = p * static_cast<double>(v.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(at));
  const std::size_t above = std::min(below + 1, v.size() - 1);
  return v[below] + (at - static_cast<double>(below)) * (v[above] - v[below]);
}

namespace {

bool digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
// Part of a name (table_2, RARM_JOINT5_Link): its digits are not a number.
bool nameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

}  // namespace

std::string reasonGroup(const std::string& reason) {
  std::string out;
  for (std::size_t i = 0; i < reason.size();) {
    const bool starts = i == 0 || !nameChar(reason[i - 1]);
    const bool sign = (reason[i] == '-' || reason[i] == '+') && i + 1 < reason.size() && digit(reason[i + 1]);
    if (!starts || !(digit(reason[i]) || sign)) {
      out += reason[i++];
      continue;
    }
    i += sign;
    while (i < reason.size() &&
           (digit(reason[i]) || (reason[i] == '.' && i + 1 < reason.size() && digit(reason[i + 1]))))
      ++i;
    out += 'N';
  }
  return out;
}

namespace {

json taskJson(const SuiteTaskRun& r) {
  json j = {{"name", r.name},
            {"expect", r.expect_feasible ? "feasible" : "infeasible"},
            {"needs", r.needs},
            {"plan_exit", r.plan_exit},
            {"timed_out", r.timed_out},
            {"seconds", r.seconds},
            {"wall_seconds", r.wall_seconds}};
  if (r.solved())
    j.update({{"style", r.style}, {"regrasps", r.regrasps}, {"dry_run_ok", r.dry_run_ok.value_or(false)}});
  if (!r.reason.empty()) j["reason"] = r.reason;
  return j;
}

// Reasons grouped (numbers collapsed), the most frequent first, each with its tasks.
json groupedReasons(const std::vector<const SuiteTaskRun*>& runs) {
  std::map<std::string, std::vector<std::string>> groups;
  for (const SuiteTaskRun* r : runs) groups[reasonGroup(r->reason)].push_back(r->name);
  std::vector<std::pair<std::string, std::vector<std::string>>> sorted(groups.begin(), groups.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  json out = json::array();
  for (const auto& [reason, tasks] : sorted)
    out.push_back({{"reason", reason}, {"count", tasks.size()}, {"tasks", tasks}});
  return out;
}

double rate(std::size_t n, std::size_t of) { return of ? static_cast<double>(n) / static_cast<double>(of) : 0.0; }

json feasibleFigures(const std::vector<const SuiteTaskRun*>& runs) {
  std::size_t solved = 0, succeeded = 0;
  std::map<std::string, int> styles, regrasps;
  std::map<std::string, std::pair<int, int>> by_need;  // tasks, succeeded
  std::vector<double> seconds;
  std::vector<const SuiteTaskRun*> failed;
  for (const SuiteTaskRun* r : runs) {
    solved += r->solved();
    succeeded += r->succeeded();
    seconds.push_back(r->seconds);
    if (r->solved()) ++styles[r->style], ++regrasps[std::to_string(r->regrasps)];
    if (!r->succeeded()) failed.push_back(r);
    for (const std::string& need : r->needs) ++by_need[need].first, by_need[need].second += r->succeeded();
  }
  json needs = json::object();
  for (const auto& [need, counts] : by_need) needs[need] = {{"tasks", counts.first}, {"succeeded", counts.second}};
  json times = {{"over_tasks", seconds.size()}};
  if (!seconds.empty()) times.update({{"median", percentile(seconds, 0.5)}, {"p90", percentile(seconds, 0.9)}});
  return {{"tasks", runs.size()},
          {"solved", solved},
          {"solved_rate", rate(solved, runs.size())},
          {"passed_dry_run", succeeded},
          {"success_rate", rate(succeeded, runs.size())},
          {"planning_seconds", times},
          {"regrasps", regrasps},
          {"styles", styles},
          {"by_need", needs},
          {"failures", groupedReasons(failed)}};
}

json infeasibleFigures(const std::vector<const SuiteTaskRun*>& runs) {
  std::size_t refused = 0, in_time = 0;
  double slowest = 0.0;
  std::vector<const SuiteTaskRun*> refusals, not_refused;
  for (const SuiteTaskRun* r : runs) {
    slowest = std::max(slowest, r->wall_seconds);
    const bool ok = r->plan_exit == 1 && !r->reason.empty();
    refused += ok;
    in_time += ok && r->wall_seconds <= kRefusalSeconds;
    (ok ? refusals : not_refused).push_back(r);
  }
  return {{"tasks", runs.size()},
          {"refused", refused},
          {"refused_within_s", kRefusalSeconds},
          {"refused_in_time", in_time},
          {"max_wall_seconds", slowest},
          {"reasons", groupedReasons(refusals)},
          {"not_refused", groupedReasons(not_refused)}};
}

}  // namespace

json summariseSuite(const std::vector<SuiteTaskRun>& runs) {
  std::vector<const SuiteTaskRun*> feasible, infeasible;
  json tasks = json::array();
  for (const SuiteTaskRun& r : runs) {
    (r.expect_feasible ? feasible : infeasible).push_back(&r);
    tasks.push_back(taskJson(r));
  }
  return {{"feasible", feasibleFigures(feasible)}, {"infeasible", infeasibleFigures(infeasible)}, {"tasks", tasks}};
}

namespace {

std::string percent(double share) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << 100.0 * share << " %";
  return out.str();
}

// "key n, key n, ..." of a JSON object of counts.
std::string counts(const json& object) {
  std::ostringstream out;
  const char* sep = "";
  for (const auto& [key, n] : object.items()) out << sep << key << ": " << n, sep = ", ";
  return object.empty() ? "none" : out.str();
}

void reasons(std::ostream& out, const std::string& title, const json& groups) {
  if (groups.empty())
    out << std::left << std::setw(28) << title << "none\n";
  else
    out << title << ":\n";
  for (const auto& g : groups)
    out << "  " << std::right << std::setw(3) << g["count"].get<int>() << "  " << g["reason"].get<std::string>()
        << "\n";
}

}  // namespace

void printSuiteSummary(const json& s, std::ostream& out) {
  const json& f = s["feasible"];
  const json& i = s["infeasible"];
  const json& run = s["run"];
  out << std::fixed << std::setprecision(2);
  out << "suite " << run["suite"].get<std::string>() << ": " << f["tasks"] << " feasible and " << i["tasks"]
      << " infeasible tasks, " << run["jobs"] << " at a time, each on one core, " << run["time_limit_s"].get<double>()
      << " s wall limit per task, " << run["wall_seconds"].get<double>() << " s in all\n";
  out << std::left << std::setw(28) << "feasible tasks solved" << f["solved"] << " / " << f["tasks"] << " ("
      << percent(f["solved_rate"].get<double>()) << "), " << f["passed_dry_run"] << " passing the dry run ("
      << percent(f["success_rate"].get<double>()) << ")\n";
  const json& t = f["planning_seconds"];
  out << std::setw(28) << "planning time";
  if (t.contains("median"))
    out << "median " << t["median"].get<double>() << " s, p90 " << t["p90"].get<double>() << " s over "
        << t["over_tasks"] << " feasible tasks\n";
  else
    out << "none\n";
  out << std::setw(28) << "re-grasps (solved)" << counts(f["regrasps"]) << "\n";
  out << std::setw(28) << "styles (solved)" << counts(f["styles"]) << "\n";
  std::ostringstream needs;
  const char* sep = "";
  for (const auto& [need, n] : f["by_need"].items())
    needs << sep << need << " " << n["succeeded"] << "/" << n["tasks"], sep = ", ";
  out << std::setw(28) << "succeeded by need" << (f["by_need"].empty() ? "none" : needs.str()) << "\n";
  reasons(out, "failures (feasible tasks)", f["failures"]);
  out << std::left << std::setw(28) << "infeasible tasks refused" << i["refused"] << " / " << i["tasks"]
      << " with exit 1 and a reason, " << i["refused_in_time"] << " within " << kRefusalSeconds << " s (slowest "
      << i["max_wall_seconds"].get<double>() << " s)\n";
  reasons(out, "refusals", i["reasons"]);
  if (!i["not_refused"].empty()) reasons(out, "infeasible, not refused", i["not_refused"]);
}

}  // namespace cellplan::app

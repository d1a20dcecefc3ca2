// `cellplan bench --suite`: the figures of a small suite (three feasible tasks and an infeasible one
// of datasets/suites/default), and the summary's arithmetic on made-up runs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "suite_summary.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json readJson(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// The exit code of a shell command, its output in `output`.
int run(const std::string& command, const fs::path& output) {
  const int status = std::system((command + " > '" + output.string() + "' 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A suite of a few of the default suite's tasks, laid out as datasets/ is (the tasks name their
// cells, objects and robot by relative paths): WORK/robots, WORK/suites/small/{cells,objects,tasks}.
class SmallSuite : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() / ("cellplan_suite_test_" + std::to_string(::getpid()));
    fs::remove_all(work_);
    const fs::path defaults = datasetsDir() / "suites/default";
    suite_ = work_ / "suites/small";
    fs::create_directories(suite_ / "tasks");
    fs::create_directory_symlink(datasetsDir() / "robots", work_ / "robots");
    fs::create_directory_symlink(defaults / "cells", suite_ / "cells");
    fs::create_directory_symlink(defaults / "objects", suite_ / "objects");
    std::vector<fs::path> tasks;
    for (const auto& e : fs::directory_iterator(defaults / "tasks")) tasks.push_back(e.path());
    std::sort(tasks.begin(), tasks.end());
    int feasible = 0, infeasible = 0;
    for (const fs::path& t : tasks) {
      const bool expect_feasible = readJson(t)["suite"]["expect"] == "feasible";
      int& taken = expect_feasible ? feasible : infeasible;
      if (taken < (expect_feasible ? 3 : 1)) fs::copy_file(t, suite_ / "tasks" / t.filename()), ++taken;
    }
    ASSERT_EQ(feasible, 3);
    ASSERT_EQ(infeasible, 1);
  }
  void TearDown() override { fs::remove_all(work_); }

  fs::path work_, suite_;
};

TEST_F(SmallSuite, BenchWritesTheFigures) {
  const fs::path out = work_ / "bench.json";
  const int code = run(cellplanProgram() + " bench --suite '" + suite_.string() + "' --out '" + out.string() +
                           "' --jobs 2 --time-limit 120",
                       work_ / "bench.log");
  std::ifstream log(work_ / "bench.log");
  const std::string said((std::istreambuf_iterator<char>(log)), {});
  ASSERT_EQ(code, 0) << said;
  EXPECT_NE(said.find("[4/4]"), std::string::npos) << said;  // a progress line per task
  EXPECT_NE(said.find("feasible tasks solved"), std::string::npos) << said;

  const json s = readJson(out);
  const json& f = s["feasible"];
  EXPECT_EQ(f["tasks"], 3);
  for (const char* key : {"solved", "solved_rate", "passed_dry_run", "success_rate", "planning_seconds", "regrasps",
                          "styles", "by_need", "failures"})
    EXPECT_TRUE(f.contains(key)) << key;
  const int solved = f["solved"];
  EXPECT_LE(f["passed_dry_run"].get<int>(), solved);
  EXPECT_DOUBLE_EQ(f["solved_rate"].get<double>(), solved / 3.0);
  int histogram = 0, styles = 0, failures = 0;
  for (const auto& [k, n] : f["regrasps"].items()) histogram += n.get<int>();
  for (const auto& [k, n] : f["styles"].items()) styles += n.get<int>();
  for (const auto& g : f["failures"]) failures += g["count"].get<int>();
  EXPECT_EQ(histogram, solved);
  EXPECT_EQ(styles, solved);
  EXPECT_EQ(failures, 3 - f["passed_dry_run"].get<int>());
  EXPECT_EQ(f["planning_seconds"]["over_tasks"], 3);
  EXPECT_LE(f["planning_seconds"]["median"].get<double>(), f["planning_seconds"]["p90"].get<double>());

  const json& i = s["infeasible"];
  EXPECT_EQ(i["tasks"], 1);
  EXPECT_EQ(i["refused"], 1) << "an infeasible task (no arm reaches one of its ends) is refused with exit 1";
  EXPECT_LE(i["max_wall_seconds"].get<double>(), app::kRefusalSeconds);

  ASSERT_EQ(s["tasks"].size(), 4u);
  for (const auto& t : s["tasks"]) {
    EXPECT_TRUE(t.contains("name") && t.contains("expect") && t.contains("plan_exit") && t.contains("seconds"));
    if (t["plan_exit"] == 0) {
      EXPECT_TRUE(t.contains("style") && t.contains("regrasps") && t.contains("dry_run_ok"));
    }
  }
  EXPECT_EQ(s["run"]["jobs"], 2);
  EXPECT_FALSE(fs::exists(suite_ / "suite_bench.json"));  // nothing written into the dataset
}

TEST_F(SmallSuite, OutputInTheSuiteIsRefused) {
  const fs::path log = work_ / "bench.log";
  EXPECT_EQ(run(cellplanProgram() + " bench --suite '" + suite_.string() + "' --out '" +
                    (suite_ / "bench.json").string() + "'",
                log),
            2);
  EXPECT_FALSE(fs::exists(suite_ / "bench.json"));
}

TEST(SuiteBench, FolderWithoutTasksIsBadInput) {
  const fs::path empty = fs::temp_directory_path() / ("cellplan_empty_suite_" + std::to_string(::getpid()));
  fs::create_directories(empty / "tasks");
  const fs::path log = empty.string() + ".log";
  EXPECT_EQ(run(cellplanProgram() + " bench --suite '" + empty.string() + "'", log), 2);
  std::ifstream in(log);
  const std::string said((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(said.find("no tasks (tasks/*.json) in it"), std::string::npos) << said;
  fs::remove_all(empty);
  fs::remove(log);
}

app::SuiteTaskRun taskRun(const std::string& name, bool feasible, int exit, double seconds, const std::string& reason) {
  app::SuiteTaskRun r;
  r.name = name;
  r.expect_feasible = feasible;
  r.plan_exit = exit;
  r.timed_out = exit == -1;
  r.seconds = r.wall_seconds = seconds;
  r.reason = reason;
  if (exit == 0) r.style = "handover", r.regrasps = 1, r.dry_run_ok = reason.empty();
  return r;
}

TEST(SuiteSummary, FiguresOfMadeUpRuns) {
  const std::vector<app::SuiteTaskRun> runs{
      taskRun("a", true, 0, 1.0, ""),
      taskRun("b", true, 0, 2.0, "dry run: refused: step 3 (transfer): collides"),
      taskRun("c", true, 1, 3.0, "no plan: no hand reaches the object at any of the 8 target placements"),
      taskRun("d", true, 1, 4.0, "no plan: no hand reaches the object at any of the 6 target placements"),
      taskRun("e", true, -1, 60.0, "timeout"),
      taskRun("f", false, 1, 12.0, "no plan: the target has no placement"),
      taskRun("g", false, 0, 1.0, ""),
  };
  const json s = app::summariseSuite(runs);
  const json& f = s["feasible"];
  EXPECT_EQ(f["tasks"], 5);
  EXPECT_EQ(f["solved"], 2);
  EXPECT_EQ(f["passed_dry_run"], 1);
  EXPECT_DOUBLE_EQ(f["success_rate"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(f["planning_seconds"]["median"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(f["planning_seconds"]["p90"].get<double>(), 4.0 + 0.6 * 56.0);
  EXPECT_EQ(f["regrasps"]["1"], 2);
  EXPECT_EQ(f["styles"]["handover"], 2);
  ASSERT_EQ(f["failures"].size(), 3u);  // the two "no hand reaches" group together, first
  EXPECT_EQ(f["failures"][0]["reason"], "no plan: no hand reaches the object at any of the N target placements");
  EXPECT_EQ(f["failures"][0]["count"], 2);
  const json& i = s["infeasible"];
  EXPECT_EQ(i["refused"], 1);
  EXPECT_EQ(i["refused_in_time"], 0);  // 12 s > 10 s
  EXPECT_DOUBLE_EQ(i["max_wall_seconds"].get<double>(), 12.0);
  ASSERT_EQ(i["not_refused"].size(), 1u);
  EXPECT_EQ(i["not_refused"][0]["tasks"][0], "g");
}

TEST(SuiteSummary, ReasonsGroupWithTheirNumbersCollapsed) {
  EXPECT_EQ(app::reasonGroup("no plan within the time limit of 10.000000 s"), "no plan within the time limit of N s");
  EXPECT_EQ(app::reasonGroup("at (0.3, -0.25) on 'table_2'"), "at (N, N) on 'table_2'");
  EXPECT_EQ(app::reasonGroup("step 12 (transfer) at 1.5 s"), "step N (transfer) at N s");
}

TEST(SuiteSummary, PercentileInterpolates) {
  EXPECT_DOUBLE_EQ(app::percentile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(app::percentile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(app::percentile({5}, 0.9), 5.0);
  EXPECT_DOUBLE_EQ(app::percentile({0, 10}, 0.9), 9.0);
}

}  // namespace
}  // namespace cellplan::test

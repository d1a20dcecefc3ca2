// Speed of the run's report (issue 18 target: under 1 s for a report): the whole of writeReport on
// the plan of task 1 (pictures rasterised in software, plots, the page), and its parts.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "execution/time_parameterization.h"
#include "execution/timed_plan.h"
#include "joint_plots.h"
#include "planning/task_planner.h"
#include "report.h"
#include "test_paths.h"

namespace {

using namespace cellplan;

struct Planned {
  planning::TaskSetup setup;
  planning::ManipulationResult result;
  execution::TimingLimits limits;
};

const Planned& planned() {
  static const Planned p = [] {
    Planned out{
        planning::setUpTask(planning::readTask(test::datasetsDir() / "tasks/task1_right_cage_to_table.json")), {}, {}};
    out.result = planning::planManipulation(out.setup.problem);
    if (!out.result.found) throw std::runtime_error("task 1 has no plan: " + out.result.reason);
    out.limits = execution::timingLimits(*out.setup.robot);
    return out;
  }();
  return p;
}

void BM_WriteReportOfTask1(benchmark::State& state) {
  const Planned& p = planned();
  const auto dir = std::filesystem::temp_directory_path() / "cellplan_bench_report";
  std::filesystem::create_directories(dir);
  const app::ReportInput in{&p.setup.scene,
                            p.setup.robot.get(),
                            &p.result.plan,
                            p.setup.object.get(),
                            app::objectPath(*p.setup.robot, p.result.plan, p.setup.task.initial_pose),
                            p.setup.task.initial_pose,
                            p.result.placed.T_world_object,
                            {},
                            "",
                            p.limits,
                            nullptr,
                            test::webDir() / "report.js",
                            {},
                            ""};
  for (auto _ : state) app::writeReport(dir, in);
  state.counters["html_MB"] = static_cast<double>(std::filesystem::file_size(dir / "report.html")) / 1e6;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteReportOfTask1)->Unit(benchmark::kMillisecond);

void BM_JointPlotsSvgOfTask1(benchmark::State& state) {
  const Planned& p = planned();
  const execution::TimedPlan timed = execution::timePlan(p.result.plan, p.limits);
  for (auto _ : state) benchmark::DoNotOptimize(app::jointPlotsSvg({p.setup.robot.get(), &timed, &p.limits}));
}
BENCHMARK(BM_JointPlotsSvgOfTask1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

#include "bench_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>

#include "execution/executor.h"
#include "geometry/errors.h"
#include "geometry/robot_loader.h"
#include "execution/simulator_client.h"
#include "execution/simulator_process.h"
#include "execution/time_parameterization.h"
#include "perception/perceive.h"
#include "planning/task_planner.h"
#include "cell_config.h"
#include "configuration_input.h"
#include "suite_bench.h"
#include "suite_summary.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BenchInput {
  std::string dataset = defaultRecordingPath();
  std::string task = defaultTaskPath();
  int repeats = 5;
  double time_scale = 100.0;
};

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(const std::vector<double>& v) { return percentile(v, 0.5); }


int bench(const BenchInput& in) {
  if (in.repeats < 1) throw geometry::InputError("--repeats must be at least 1");
  const std::vector<std::string> stages{"perception", "grasps and placements", "graph planning", "time parameterisation",
                                        "execution (scaled)"};
  std::map<std::string, std::vector<double>> seconds;
  double motion = 0;
  const planning::Task task = planning::readTask(in.task);
  perception::PerceptionOptions perception_options;  // the robot filtered out, as `cellplan run` perceives
  perception_options.robot_filter.robot = geometry::loadRobot(task.robot);
  for (int r = 0; r < in.repeats; ++r) {
    std::cerr << "\rbench: repeat " << r + 1 << "/" << in.repeats << std::flush;
    auto t = Clock::now();
    const perception::PerceivedCell cell = perception::perceive(perception::openDataset(in.dataset), perception_options);
    seconds["perception"].push_back(since(t));
    // Planned in the scene file of the task (the perceived one needs the object's pieces dropped,
    // which `cellplan run` does); what is timed is the stage, the same work either way.
    t = Clock::now();
    const planning::TaskSetup setup = planning::setUpTask(task);
    seconds["grasps and placements"].push_back(since(t));
    t = Clock::now();
    const planning::ManipulationResult result = planning::planManipulation(setup.problem);
    seconds["graph planning"].push_back(since(t));
    if (!result.found) {
      std::cout << "\nno plan: " << result.reason << "\n";
      return 1;
    }
    t = Clock::now();
    const execution::TimingLimits limits = execution::timingLimits(*setup.robot);
    motion = 0;
    for (const auto& step : result.plan.steps) motion += execution::parameterize(step.path, limits).duration();
    seconds["time parameterisation"].push_back(since(t));
    t = Clock::now();
    execution::SimulatorProcess sim(siblingProgram("hironx-sim"), in.time_scale, "");
    execution::SimulatorClient controller(*setup.robot, sim.address());
    const auto done = execution::executePlan(execution::MotionChecker(setup.robot, &setup.scene), result.plan, controller, {}, {});
    seconds["execution (scaled)"].push_back(since(t));
    if (!done.ok) {
      std::cout << "\nexecution failed: " << done.reason << "\n";
      return 1;
    }
  }
  std::cerr << "\n";
  std::cout << "cellplan bench: " << fs::path(in.dataset).filename().string() << ", " << task.name << ", median of "
            << in.repeats << " repeats\n";
  std::cout << std::left << std::setw(26) << "stage" << std::right << std::setw(12) << "median ms" << std::setw(12) << "min ms"
            << std::setw(12) << "max ms" << "\n";
  double total = 0;
  for (const std::string& stage : stages) {
    const auto& v = seconds[stage];
    total += median(v);
    std::cout << std::left << std::setw(26) << stage << std::right << std::fixed << std::setprecision(2) << std::setw(12)
              << 1000 * median(v) << std::setw(12) << 1000 * *std::min_element(v.begin(), v.end()) << std::setw(12)
              << 1000 * *std::max_element(v.begin(), v.end()) << "\n";
  }
  std::cout << std::left << std::setw(26) << "all stages" << std::right << std::setw(12) << 1000 * total << "\n";
  std::cout << "motion time " << std::setprecision(2) << motion << " s, executed at x" << in.time_scale << "\n";
  return 0;
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<BenchInput>();
  auto suite = std::make_shared<SuiteBenchInput>();
  CLI::App* cmd = app.add_subcommand("bench", "Time each stage (perception, grasps and placements, graph planning, time "
                                              "parameterisation, execution in scaled time), medians over repeats; or, "
                                              "with --suite, plan and dry-run every task of a suite");
  const std::vector<CLI::Option*> stages{
      cmd->add_option("--dataset", in->dataset, "depth dataset")->capture_default_str(),
      cmd->add_option("--task", in->task, "task.json")->capture_default_str(),
      cmd->add_option("--repeats", in->repeats, "how many times")->capture_default_str()->check(CLI::Range(1, 1000)),
      cmd->add_option("--time-scale", in->time_scale, "hironx-sim's speed-up")
          ->capture_default_str()
          ->check(finiteNumberIn(kTimeScaleRange))};
  CLI::Option* suite_folder = cmd->add_option(
      "--suite", suite->suite,
      "suite folder (DIR/tasks/*.json): each task planned by its own process on its own core, each plan dry-run; "
      "success rate, planning times, re-grasps, styles, failures by reason printed and written as JSON");
  const std::vector<CLI::Option*> suite_options{
      cmd->add_option("--jobs", suite->jobs, "--suite: tasks at a time (default: one per core)")->check(CLI::Range(1, 256)),
      cmd->add_option("--out", suite->out, "--suite: the figures' JSON file")->capture_default_str()->check(outputFile()),
      cmd->add_option("--time-limit", suite->time_limit, "--suite: s of wall time a task's process may take, then killed")
          ->capture_default_str()
          ->check(finiteNumberIn(1, 3600))};
  for (CLI::Option* o : stages) suite_folder->excludes(o);
  for (CLI::Option* o : suite_options) o->needs(suite_folder);
  cmd->callback([in, suite, suite_folder, &exit_code] { exit_code = suite_folder->count() ? benchSuite(*suite) : bench(*in); });
}

}  // namespace cellplan::app

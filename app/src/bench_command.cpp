#include "bench_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>

#include "cell/cell_job.h"
#include "cell_config.h"
#include "configuration_input.h"
#include "geometry/errors.h"
#include "suite_bench.h"
#include "suite_summary.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;

struct BenchInput {
  std::string dataset = defaultRecordingPath();
  std::string task = defaultTaskPath();
  int repeats = 5;
  double time_scale = 100.0;
};

double median(const std::vector<double>& v) { return percentile(v, 0.5); }

int bench(const BenchInput& in) {
  if (in.repeats < 1) throw geometry::InputError("--repeats must be at least 1");
  const std::vector<std::string> stages{"perception", "grasps and placements", "graph planning",
                                        "time parameterisation", "execution (scaled)"};
  std::map<std::string, std::vector<double>> seconds;
  double motion = 0;
  // The job as `cellplan run` runs it (cell_job.h), each stage's time taken from it.
  cell::CellJobRequest request;
  request.task = planning::readTask(in.task);
  request.dataset = in.dataset;
  request.controller = cell::ControllerChoice{};
  request.controller->simulator = siblingProgram("hironx-sim");
  request.controller->time_scale = in.time_scale;
  const planning::Task& task = request.task;
  const fs::path work = fs::temp_directory_path() / ("cellplan-bench-" + std::to_string(::getpid()));
  for (int r = 0; r < in.repeats; ++r) {
    std::cerr << "\rbench: repeat " << r + 1 << "/" << in.repeats << std::flush;
    fs::remove_all(work);
    fs::create_directories(work);
    const cell::CellJobResult job = cell::runCellJob(request, work);
    fs::remove_all(work);
    if (job.exit == 2) throw geometry::InputError(job.reason);
    if (!job.ok()) {
      std::cout << "\n" << job.reason << "\n";
      return 1;
    }
    const double setup = job.planned->setup.seconds;
    seconds["perception"].push_back(job.perception_s);
    seconds["grasps and placements"].push_back(setup);
    seconds["graph planning"].push_back(job.planned->seconds - setup);
    seconds["time parameterisation"].push_back(job.timing_s);
    seconds["execution (scaled)"].push_back(job.execution_s);
    motion = job.executed->motion_time;
  }
  std::cerr << "\n";
  std::cout << "cellplan bench: " << fs::path(in.dataset).filename().string() << ", " << task.name << ", median of "
            << in.repeats << " repeats\n";
  std::cout << std::left << std::setw(26) << "stage" << std::right << std::setw(12) << "median ms" << std::setw(12)
            << "min ms" << std::setw(12) << "max ms"
            << "\n";
  double total = 0;
  for (const std::string& stage : stages) {
    const auto& v = seconds[stage];
    total += median(v);
    std::cout << std::left << std::setw(26) << stage << std::right << std::fixed << std::setprecision(2)
              << std::setw(12) << 1000 * median(v) << std::setw(12) << 1000 * *std::min_element(v.begin(), v.end())
              << std::setw(12) << 1000 * *std::max_element(v.begin(), v.end()) << "\n";
  }
  std::cout << std::left << std::setw(26) << "all stages" << std::right << std::setw(12) << 1000 * total << "\n";
  std::cout << "motion time " << std::setprecision(2) << motion << " s, executed at x" << in.time_scale << "\n";
  return 0;
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<BenchInput>();
  auto suite = std::make_shared<SuiteBenchInput>();
  CLI::App* cmd = app.add_subcommand("bench",
                                     "Time each stage (perception, grasps and placements, graph planning, time "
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
      cmd->add_option("--jobs", suite->jobs, "--suite: tasks at a time (default: one per core)")
          ->check(CLI::Range(1, 256)),
      cmd->add_option("--out", suite->out, "--suite: the figures' JSON file")
          ->capture_default_str()
          ->check(outputFile()),
      cmd->add_option("--time-limit", suite->time_limit,
                      "--suite: s of wall time a task's process may take, then killed")
          ->capture_default_str()
          ->check(finiteNumberIn(1, 3600))};
  for (CLI::Option* o : stages) suite_folder->excludes(o);
  for (CLI::Option* o : suite_options) o->needs(suite_folder);
  cmd->callback(
      [in, suite, suite_folder, &exit_code] { exit_code = suite_folder->count() ? benchSuite(*suite) : bench(*in); });
}

}  // namespace cellplan::app

#include "plan_command.h"

#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "cell/cell_stages.h"
#include "cell_config.h"
#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "planning/task_planner.h"

namespace cellplan::app {
namespace {

struct PlanInput {
  std::string task;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<double> time_limit;
  bool explain = false;
  std::string search = "fewest-regrasps";
};

int plan(const PlanInput& in) {
  const planning::Task task = planning::readTask(in.task);
  planning::ManipulationOptions options = planning::manipulationOptions(task);
  options.seed = in.seed.value_or(task.options.seed);
  options.time_limit = in.time_limit.value_or(task.options.time_limit);
  if (in.search == "depth-first")
    options.mode = planning::SearchMode::kDepthFirst;
  else if (in.search != "fewest-regrasps")
    throw geometry::InputError("--search: expected fewest-regrasps or depth-first");

  std::cerr << "plan: " << task.name << ": setting up (grasps, target placements)\n";
  const planning::TaskSetup setup = planning::setUpTask(task);
  std::cerr << "plan: " << setup.problem.grasps.size() << " grasps, " << setup.problem.targets.size()
            << " target placements (" << std::fixed << std::setprecision(2) << setup.seconds
            << " s); building the graph (intermediate places and hand-over poses sampled as needed) and searching\n";
  if (setup.problem.targets.empty()) {
    std::cout << "no plan: the target has no placement: " << setup.no_target_reason << "\n";
    return 1;
  }
  const auto started = std::chrono::steady_clock::now();
  planning::ManipulationResult result = planning::planManipulation(setup.problem, options);
  planning::describeCell(setup, result.plan);
  const auto& st = result.stats;
  std::cout << std::fixed << std::setprecision(3);
  // The figure a suite benchmark reads: set-up and graph, the process's start-up left out.
  const double planning_seconds =
      setup.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "planning: " << planning_seconds << " s\n";
  result.plan.stats["seconds_planning"] = planning_seconds;
  if (in.explain || !result.found) {
    std::cout << "graph: " << st.nodes << " holds, " << st.edges << " edges (" << st.edges_planned << " planned, "
              << st.edges_failed << " without a motion), " << st.searches << " searches, " << st.collision_checks
              << " collision checks\n";
    std::cout << "samples: " << st.targets_evaluated << " of " << st.targets_total << " target placements evaluated, "
              << st.places_kept << " of " << st.places_sampled << " intermediate places and " << st.air_kept << " of "
              << st.air_sampled << " hand-over poses kept\n";
    for (int c = 0; c < planning::kComponents; ++c)
      if (!st.component_nodes.empty() && st.component_nodes[c] > 0)
        std::cout << "  " << std::setw(3) << st.component_nodes[c] << " holds in " << planning::componentName(c)
                  << "\n";
  }
  if (!result.found) {
    std::cout << "no plan: " << result.reason << "\n";
    return 1;
  }
  std::cout << "plan: style " << result.plan.style << ", " << st.regrasps << " re-grasp"
            << (st.regrasps == 1 ? "" : "s");
  if (options.mode == planning::SearchMode::kDepthFirst)
    std::cout << " (" << st.regrasps_before_merge << " before merging)";
  std::cout << ", " << result.plan.steps.size() << " steps\n";
  std::cout << "time: setup " << setup.seconds << " s, nodes " << st.seconds_nodes << " s, search " << st.seconds_search
            << " s, edges " << st.seconds_edges << " s, merge " << st.seconds_merge << " s\n";
  if (in.explain) {
    std::cout << "path through the components:\n";
    for (const std::string& c : result.path) std::cout << "  -> " << c << "\n";
    for (const auto& step : result.plan.steps)
      std::cout << "  " << std::left << std::setw(9) << planning::toString(step.kind) << std::right << " "
                << std::setw(5) << step.arm << (step.grasp ? " grasp " + std::to_string(*step.grasp) : std::string())
                << ", " << step.path.size() << " waypoints\n";
  }
  if (!in.out.empty()) {
    planning::writePlan(in.out, *setup.robot, result.plan);
    std::cout << "written to " << in.out << "\n";
    if (in.explain) {
      const std::string dot = in.out + ".graph.dot";
      const auto svg = cell::writeGraph(dot, result.graphviz);
      std::cout << "graph written to " << dot;
      if (svg) std::cout << " and " << svg->string();
      std::cout << "\n";
    }
  }
  return 0;
}

}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<PlanInput>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a task (task.json) with the dual-arm manipulation graph");
  cmd->add_option("task", in->task, "task.json")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", in->out, "plan.json to write")->check(outputFile());
  cmd->add_option("--seed", in->seed, "random seed (default: the task's)")->check(seedRange());
  cmd->add_option("--time-limit", in->time_limit, "seconds for the whole query (default: the task's)")
      ->check(finiteNumberIn(kTimeLimitRange));
  cmd->add_option("--search", in->search, "fewest-regrasps (default) or depth-first (the paper's, then merging)");
  cmd->add_flag("--explain", in->explain,
                "print the path through the graph's components and write the graph (Graphviz)");
  cmd->callback([in, &exit_code] { exit_code = plan(*in); });
}

}  // namespace cellplan::app

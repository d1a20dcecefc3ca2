#include "run_command.h"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <memory>
#include <iostream>
#include <optional>
#include <sstream>

#include "execution/executor.h"
#include "execution/ros_controller.h"
#include "execution/simulator_client.h"
#include "execution/simulator_process.h"
#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "perception/perceive.h"
#include "cell_config.h"
#include "cell_stages.h"
#include "configuration_input.h"
#include "report.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RunInput {
  std::string dataset = defaultRecordingPath();
  perception::DatasetOptions dataset_options;  // a bag's --depth-topic, --info-topic
  std::string task = defaultTaskPath();
  std::string target;
  std::string out = "out/run";
  double time_scale = 20.0;
  std::optional<std::uint64_t> seed;
  std::string controller;  // HOST:PORT of a controller already running, or "ros" (the cell's ROS interface); empty: start hironx-sim
  std::string robot_at;    // "auto": a dataset without a camera pose gets a virtual robot at its table
  std::string config;      // cell.yaml
  std::string robot;       // a robot of datasets/robots by name; empty: the task's
  execution::TimingOptions timing;  // --safety-factor, --max-velocity
  std::optional<double> time_limit;
  std::string unknown = "obstacle";  // --unknown
  bool force = false;  // replace a non-empty --out
};

// The cell's defaults from cell.yaml (cell_config.h) for every flag not given on the command line.
CellSettings applyCellConfig(CLI::App& cmd, RunInput& in) {
  if (in.config.empty()) return {};
  const CellSettings s = readCellSettings(in.config);
  const auto take = [&](const char* flag, const auto& setting, auto& value) {
    if (setting && cmd.count(flag) == 0) value = *setting;
  };
  take("--dataset", s.dataset, in.dataset);
  take("--task", s.task, in.task);
  take("--out", s.out, in.out);
  take("--target", s.target, in.target);
  take("--time-scale", s.time_scale, in.time_scale);
  take("--seed", s.seed, in.seed);
  take("--robot-at", s.robot_at, in.robot_at);
  take("--robot", s.robot, in.robot);
  take("--controller", s.controller, in.controller);
  take("--time-limit", s.time_limit, in.time_limit);
  take("--safety-factor", s.safety_factor, in.timing.safety_factor);
  take("--max-velocity", s.max_velocity, in.timing.max_velocity);
  return s;
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string fixed(double x, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

int run(const RunInput& in, const CellSettings& settings) {
  const auto start = Clock::now();
  // Everything goes to a temporary sibling folder, renamed into place at the end: a failed run
  // leaves no half-written output.
  const fs::path out = geometry::checkOutputFolder(in.out, in.force, "--out");
  const fs::path work = geometry::temporarySibling(out);
  fs::create_directories(work);
  std::vector<std::pair<std::string, std::string>> figures;
  const auto fail = [&](int code, const std::string& why) {
    std::cout << "run failed: " << why << "\n";
    std::error_code ec;
    fs::remove_all(work, ec);  // no half-written output: the old one, if any, is untouched
    std::cout << in.out << " not written\n";
    return code;
  };
  try {
    // The task and its target first: a malformed one is refused before the long perception.
    planning::Task requested = planning::readTask(in.task);
    if (!in.target.empty()) requested.target = planning::parsePlacementTarget(in.target), requested.target_pose.reset();
    if (!in.robot.empty()) requested.robot = robotPathNamed(in.robot);
    // 1. Perception.
    std::cerr << "[1/4] perceiving " << in.dataset << "\n";
    auto t = Clock::now();
    const perception::Dataset dataset = perception::openDataset(in.dataset, in.dataset_options);
    for (const std::string& note : dataset.notes) std::cerr << "      note: " << note << "\n";
    perception::PerceptionOptions perception_options;
    perception_options.unknown_as_obstacle = in.unknown == "obstacle";
    const PerceivedTask perceived = perceiveForTask(dataset, std::move(requested), in.robot_at, perception_options);
    const perception::PerceivedCell& cell = perceived.cell;
    const planning::Task& task = perceived.task;
    const int dropped = perceived.object_pieces;
    perception::writePerceivedCell(cell, work / "cell");
    const double perceive_s = since(t);
    std::string surfaces;
    for (const auto& s : cell.scene.support_surfaces) surfaces += (surfaces.empty() ? "" : ", ") + s.id + " at " + fixed(s.height, 3) + " m";
    figures.push_back({"perception", std::to_string(dataset.frames.size()) + " frames, " + std::to_string(cell.stats.points_robot) +
                                         " points on the robot removed, " + std::to_string(cell.stats.points_kept) +
                                         " points kept; " + std::to_string(cell.scene.support_surfaces.size()) + " support surfaces (" +
                                         surfaces + "), " + std::to_string(cell.scene.obstacles.size()) + " obstacles (" +
                                         std::to_string(dropped) + " pieces taken as the object itself); " + fixed(perceive_s) + " s"});

    // 2. Planning in the perceived cell.
    std::cerr << "[2/4] planning " << task.name << " in the perceived cell\n";
    t = Clock::now();
    // Planned in the scene as written, so that plan and scene.json agree to the digit.
    const PlannedTask planned = planTask(task, geometry::readScene(work / "cell/scene.json"), in.seed.value_or(task.options.seed),
                                         in.time_limit.value_or(task.options.time_limit));
    const planning::TaskSetup& setup = planned.setup;
    const planning::ManipulationResult& result = planned.result;
    const double plan_s = since(t);
    const std::string graph_file = writeGraph(work / "graph.dot", result.graphviz) ? "graph.svg" : "graph.dot";
    if (!result.found) return fail(1, "no plan: " + result.reason);
    planning::writePlan(work / "plan.json", *setup.robot, result.plan);
    std::string path;
    for (const auto& c : result.path) path += (path.empty() ? "" : " -> ") + c;
    figures.push_back({"planning", "style " + result.plan.style + ", " + std::to_string(result.stats.regrasps) + " re-grasp(s), " +
                                       std::to_string(result.plan.steps.size()) + " steps; " + path + "; " + fixed(plan_s) +
                                       " s (set-up " + fixed(setup.seconds) + " s)"});

    // 3. Execution: on hironx-sim (our own, with the perceived cell for its collision checks), on a
    // running controller, or on the cell's ROS interface.
    const bool ros = in.controller == "ros";
    if (ros)
      std::cerr << "[3/4] executing " << setup.robot->name() << "'s plan on the cell's ROS interface\n";
    else
      std::cerr << "[3/4] executing " << setup.robot->name() << "'s plan on hironx-sim (time x" << in.time_scale << ")\n";
    t = Clock::now();
    execution::ExecutionOptions exec;
    exec.timing = in.timing;
    const execution::TimingLimits limits = execution::timingLimits(*setup.robot, exec.timing);
    const execution::MotionChecker checker = execution::MotionChecker::forPlan(setup.robot, result.plan);
    execution::writeTrajectory(work / "trajectory.json", checker, result.plan, limits);
    std::optional<execution::SimulatorProcess> sim;
    if (in.controller.empty())
      sim.emplace(siblingProgram("hironx-sim"), in.time_scale, (work / "cell/scene.json").string(), task.robot.string());
    std::unique_ptr<execution::Controller> controller;
    if (ros)
      controller = execution::connectRosController(*setup.robot, rosControllerOptions(settings, *setup.robot));
    else
      controller = std::make_unique<execution::SimulatorClient>(*setup.robot, sim ? sim->address() : in.controller);
    std::ofstream log(work / "execution.log");
    const execution::ExecutionResult done = execution::executePlan(checker, result.plan, *controller, exec,
                                                                   [&](const std::string& line) { log << line << std::endl; });
    if (sim) sim->kill();
    if (!done.ok)
      return fail(1, "execution stopped at step " + std::to_string(*done.failed_step) + ": " + done.reason + "; " +
                         (done.stop_confirmed ? "" : "STOP NOT CONFIRMED: ") + done.stop);
    geometry::Pose placed;
    const std::vector<Eigen::Vector3d> object_path = objectPath(*setup.robot, result.plan, task.initial_pose, &placed);
    const double error_mm = (placed.translation() - result.placed.T_world_object.translation()).norm() * 1000;
    const double error_deg = geometry::rotationDistance(placed.linear(), result.placed.T_world_object.linear()) * 180 / M_PI;
    figures.push_back({"execution", std::to_string(done.steps_done) + " steps, " + fixed(done.motion_time) + " s of motion in " +
                                        fixed(since(t)) + " s; object put down " + fixed(error_mm, 1) + " mm and " + fixed(error_deg, 1) +
                                        " deg from the planned placement"});

    // 4. The report, then the output into place.
    std::cerr << "[4/4] writing the report\n";
    ReportInput report{&cell.scene, setup.robot.get(), &result.plan, setup.object.get(), object_path, task.initial_pose,
                       result.placed.T_world_object, figures, graph_file, limits, &cell.cloud,
                       fs::path(siblingProgram("web")) / "report.js"};
    if (!fs::is_regular_file(report.page_script))
      std::cerr << "      note: " << report.page_script.string() << " not found: the report has no 3D view (build the console's page)\n";
    writeReport(work, report);
    geometry::replaceFolder(work, out);
    std::cout << "robot: " << setup.robot->name() << " (" << task.robot.string() << ")\n"
              << "surfaces: " << cell.scene.support_surfaces.size() << " (" << surfaces << ")\n"
              << "style: " << result.plan.style << ", re-grasps: " << result.stats.regrasps << "\n"
              << "planning time: " << fixed(plan_s) << " s, motion time: " << fixed(done.motion_time) << " s\n"
              << "object placed " << fixed(error_mm, 1) << " mm, " << fixed(error_deg, 1) << " deg from the target placement\n"
              << "outputs in " << in.out << " (report.html)\n"
              << "total " << fixed(since(start)) << " s\n";
    return 0;
  } catch (const execution::ControllerError& e) {
    return fail(1, std::string("controller: ") + e.what());
  } catch (...) {
    std::error_code ec;
    fs::remove_all(work, ec);  // whatever went wrong, nothing half-written stays
    throw;
  }
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<RunInput>();
  CLI::App* cmd = app.add_subcommand("run", "The whole job: perceive a dataset, plan the task in it, execute on hironx-sim, report");
  cmd->add_option("--dataset", in->dataset, "depth dataset of the cell (a TUM folder, PCD, depth PNG or ROS bag)")->capture_default_str();
  addBagTopicOptions(*cmd, in->dataset_options.depth_topic, in->dataset_options.info_topic);
  cmd->add_option("--task", in->task, "task.json: robot, object, its initial pose and the target (its scene is replaced by the perceived one)")
      ->capture_default_str();
  cmd->add_option("--target", in->target, "surface=ID,x=X,y=Y[,yaw=DEG][,down=+z]: overrides the task's target (a surface not in the "
                                          "perceived scene means the one under the point)");
  cmd->add_option("--out", in->out, "output folder, written whole when the run succeeds; a non-empty one only with --force")
      ->capture_default_str();
  cmd->add_flag("--force", in->force, "replace a non-empty --out folder (as a whole, once the run succeeded)");
  cmd->add_option("--time-scale", in->time_scale, "simulated controller's speed-up")
      ->capture_default_str()
      ->check(finiteNumberIn(kTimeScaleRange));
  cmd->add_option("--seed", in->seed, "planner seed (default: the task's)")->check(seedRange());
  cmd->add_option("--robot-at", in->robot_at, "auto: for a dataset without a camera pose, a virtual HiroNX in front of its largest "
                                              "table, moving the task's object between two free spots of it");
  cmd->add_option("--controller", in->controller, "HOST:PORT of a running controller to execute on instead of starting hironx-sim, "
                                                  "or ros: the cell's ROS interface at ROS_MASTER_URI (names from cell.yaml's ros:)");
  cmd->add_option("--robot", in->robot, "a robot of the datasets by name (hironx, nextage; default: the task's)");
  addUnknownOption(*cmd, in->unknown);
  cmd->add_option("--config", in->config, "cell.yaml with the cell's settings (flags override it)");
  cmd->add_option("--time-limit", in->time_limit, "planner seconds (default: the task's)")->check(finiteNumberIn(kTimeLimitRange));
  cmd->add_option("--safety-factor", in->timing.safety_factor, "scale on every velocity cap (the joints' real limits and --max-velocity), squared on the accelerations: the motion takes 1/f as long")
      ->capture_default_str()
      ->check(finiteNumberIn(kSafetyFactorRange));
  cmd->add_option("--max-velocity", in->timing.max_velocity, "rad/s cap for the arms")
      ->capture_default_str()
      ->check(finiteNumberIn(kMaxVelocityRange));
  cmd->callback([cmd, in, &exit_code] {
    const CellSettings settings = applyCellConfig(*cmd, *in);
    exit_code = run(*in, settings);
  });
}

}  // namespace cellplan::app

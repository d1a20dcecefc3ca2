#include "run_command.h"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cell/cell_job.h"
#include "cell/job_summary.h"
#include "cell_config.h"
#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "perception/perceive.h"
#include "planning/manipulation_graph.h"
#include "planning/object_model.h"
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
  std::string controller;  // HOST:PORT of a controller already running, or "ros" (the cell's ROS interface); empty:
                           // start hironx-sim
  std::string robot_at;    // "auto": a dataset without a camera pose gets a virtual robot at its table
  std::string object;      // "auto" or a perceived object's id: that object is moved; empty: the task's
  std::optional<double> object_mass;  // kg of the perceived object (assumed when absent)
  std::string object_mesh;            // its known model, registered to what was seen
  double object_scale = 1.0;          // the model's units to metres
  std::string config;                 // cell.yaml
  std::string robot;                  // a robot of datasets/robots by name; empty: the task's
  execution::TimingOptions timing;    // --safety-factor, --max-velocity
  std::optional<double> time_limit;
  std::string unknown = "obstacle";  // --unknown
  bool force = false;                // replace a non-empty --out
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

std::string surfacesOf(const geometry::Scene& scene) {
  std::string surfaces;
  for (const auto& s : scene.support_surfaces)
    surfaces += (surfaces.empty() ? "" : ", ") + s.id + " at " + fixed(s.height, 3) + " m";
  return surfaces;
}

std::string perceptionFigures(const cell::CellJobResult& job) {
  const perception::PerceivedCell& cell = job.perceived->cell;
  const std::string robot = job.perceived->robot_placed ? " readings where the virtual robot stands (kept), "
                                                        : " points on the robot removed, ";
  return std::to_string(cell.stats.frames) + " frames, " + std::to_string(cell.stats.points_robot) + robot +
         std::to_string(cell.stats.points_kept) + " points kept; " +
         std::to_string(cell.scene.support_surfaces.size()) + " support surfaces (" + surfacesOf(cell.scene) + "), " +
         std::to_string(cell.scene.obstacles.size()) + " obstacles (" + std::to_string(job.perceived->object_pieces) +
         " pieces taken as the object itself), " + std::to_string(cell.scene.objects.size()) + " objects perceived; " +
         fixed(job.perception_s) + " s";
}

// What each stage did, for the report: as far as the job got.
std::vector<std::pair<std::string, std::string>> stageFigures(const cell::CellJobResult& job) {
  std::vector<std::pair<std::string, std::string>> out;
  if (job.perceived) out.emplace_back("perception", perceptionFigures(job));
  if (job.planned && job.planned->result.found) {
    const planning::ManipulationResult& result = job.planned->result;
    std::string path;
    for (const auto& c : result.path) path += (path.empty() ? "" : " -> ") + c;
    out.emplace_back("planning", "style " + result.plan.style + ", " + std::to_string(result.stats.regrasps) +
                                     " re-grasp(s), " + std::to_string(result.plan.steps.size()) + " steps; " + path +
                                     "; " + fixed(job.planning_s) + " s (set-up " + fixed(job.planned->setup.seconds) +
                                     " s)");
  } else if (job.planned) {
    out.emplace_back("planning", "no plan (" + fixed(job.planning_s) + " s): " + job.planned->result.reason);
  }
  if (job.executed) {
    const execution::ExecutionResult& done = *job.executed;
    out.emplace_back("execution", std::to_string(done.steps_done) + " steps, " + fixed(done.motion_time) +
                                      " s of motion in " + fixed(job.execution_s) + " s; " +
                                      (done.ok ? cell::placementOutcome(job) : done.reason));
  }
  return out;
}

// What the run took for granted rather than measured, for the report: the recording, the task
// and object, where the robot stands, the space no camera saw, the object's mass, and who measured
// the outcome.
std::vector<std::pair<std::string, std::string>> assumptions(const cell::CellJobRequest& request,
                                                             const cell::CellJobResult& job) {
  std::vector<std::pair<std::string, std::string>> out;
  out.emplace_back("recording",
                   request.dataset.empty() ? "none: planned in the task's own scene" : request.dataset.string());
  const std::string task = job.planned ? job.planned->setup.task.name : request.task.name;
  out.emplace_back("task", task + " (" + request.task.source.string() + ")");
  if (job.perceived) {
    const cell::PerceivedTask& p = *job.perceived;
    const std::string source = p.object.source == "perceived" ? "perceived in the recording"
                               : p.object.source == "virtual" ? "virtual: the task's object, put on the real table"
                                                              : "the task's, where the task says it is";
    out.emplace_back("object", p.object.id + ", " + source + "; " + fixed(p.object.mass_kg, 2) + " kg" +
                                   (p.object.mass_assumed ? " (assumed, not measured)" : " (given)"));
    if (p.fit) out.emplace_back("object model", p.fit->why);
    out.emplace_back("robot", p.robot_placed ? "virtual: the recording has no camera pose, so a HiroNX was put at its "
                                               "largest table (--robot-at auto)"
                                             : "where the recording's camera calibration puts it");
    const std::size_t unknown = p.cell.stats.unknown_boxes;
    out.emplace_back("unseen space",
                     !request.perception.unknown_as_obstacle
                         ? "treated as free (--unknown free): the plan may pass where no camera saw"
                         : "an obstacle: " + std::to_string(unknown) + " cells no camera saw are kept out of");
  }
  out.emplace_back("outcome", job.executed && job.executed->ok ? cell::placementOutcome(job) : "not executed");
  return out;
}

// The perceived object the job moves (drawn as the object, not among the others); empty when it
// moves the task's.
std::string movedPerceivedObject(const cell::CellJobResult& job) {
  return job.perceived && job.perceived->object.source == "perceived" ? job.perceived->object.id : "";
}

// A failed run's folder: what it wrote before it failed, its report and summary.
void writeFailure(const fs::path& work, const cell::CellJobRequest& request, const cell::CellJobResult& job) {
  FailureReportInput report;
  report.stage = job.failed_stage ? cell::toString(*job.failed_stage) : "";
  report.reason = job.reason;
  report.figures = stageFigures(job);
  for (auto& a : assumptions(request, job)) report.figures.push_back(std::move(a));
  if (job.perceived) {
    report.scene = &job.perceived->cell.scene;
    report.robot = job.perceived->robot.get();
    report.initial = job.perceived->task.initial_pose;
    report.moved_object = movedPerceivedObject(job);
  }
  if (job.planned) {
    report.robot = job.planned->setup.robot.get();
    report.object = job.planned->setup.object.get();
    const std::vector<int>& holds = job.planned->result.stats.component_nodes;
    for (std::size_t c = 0; c < holds.size(); ++c)
      report.components.emplace_back(planning::componentName(static_cast<int>(c)), holds[c]);
    report.graph_file = fs::exists(work / "graph.svg") ? "graph.svg" : "graph.dot";
  }
  writeFailureReport(work, report);
}

int run(const RunInput& in, const CellSettings& settings) {
  const auto start = Clock::now();
  // Everything goes to a temporary sibling folder, renamed into place at the end: a failed run
  // leaves no half-written output.
  const fs::path out = geometry::checkOutputFolder(in.out, in.force, "--out");
  const fs::path work = geometry::temporarySibling(out);
  fs::create_directories(work);
  try {
    // The task and its target first: a malformed one is refused before the long perception.
    cell::CellJobRequest request;
    request.task = planning::readTask(in.task);
    if (!in.target.empty())
      request.task.target = planning::parsePlacementTarget(in.target), request.task.target_pose.reset();
    if (!in.robot.empty()) request.task.robot = robotPathNamed(in.robot);
    request.dataset = in.dataset;
    request.dataset_options = in.dataset_options;
    request.object = {in.robot_at, in.object, in.object_mass, !in.target.empty(), in.object_mesh, in.object_scale};
    if (!in.object_mesh.empty()) {
      if (in.object.empty())
        throw geometry::InputError("--object-mesh: it is the model of a perceived object: give --object");
      planning::ObjectOptions model;
      model.scale = in.object_scale;
      planning::loadObject(in.object_mesh, model);  // refused now, not after the long perception
    }
    request.perception.unknown_as_obstacle = in.unknown == "obstacle";
    request.seed = in.seed;
    request.time_limit = in.time_limit;
    // Executed on hironx-sim (our own, with the perceived cell for its collision checks), on a
    // running controller, or on the cell's ROS interface.
    request.controller =
        cell::ControllerChoice{in.controller, settings.ros, siblingProgram("hironx-sim"), in.time_scale, "", "", ""};
    request.execution.timing = in.timing;
    cell::CellJobEvents events;
    events.stage = [](cell::CellStage stage, const std::string& what) {
      std::cerr << "[" << static_cast<int>(stage) + 1 << "/4] " << what << "\n";
    };
    events.note = [](const std::string& note) { std::cerr << "      note: " << note << "\n"; };
    const cell::CellJobResult job = cell::runCellJob(request, work, events);
    if (job.exit == 2) throw geometry::InputError(job.reason);
    if (job.exit != 0) {
      // What it did, why it stopped and what it saw, in the output folder: a diagnosis, not a line.
      std::cout << "run failed: " << job.reason << "\n";
      writeFailure(work, request, job);
      cell::writeJobSummary(work / "summary.json",
                            cell::summarise(out.filename().string(), request, job, since(start)));
      geometry::replaceFolder(work, out);
      std::cout << "the failed run's report: " << (out / "report.html").string() << "\n";
      return job.exit;
    }

    // The report and the summary, then the output into place.
    std::cerr << "[4/4] writing the report\n";
    const perception::PerceivedCell& cell = job.perceived->cell;
    const planning::TaskSetup& setup = job.planned->setup;
    const planning::ManipulationResult& result = job.planned->result;
    const std::vector<Eigen::Vector3d> object_path = objectPath(*setup.robot, result.plan, setup.task.initial_pose);
    const execution::TimingLimits limits = execution::timingLimits(*setup.robot, request.execution.timing);
    ReportInput report{&cell.scene,
                       setup.robot.get(),
                       &result.plan,
                       setup.object.get(),
                       object_path,
                       setup.task.initial_pose,
                       result.placed.T_world_object,
                       stageFigures(job),
                       fs::exists(work / "graph.svg") ? "graph.svg" : "graph.dot",
                       limits,
                       &cell.cloud,
                       fs::path(siblingProgram("web")) / "report.js",
                       assumptions(request, job),
                       movedPerceivedObject(job)};
    if (!fs::is_regular_file(report.page_script))
      std::cerr << "      note: " << report.page_script.string()
                << " not found: the report has no 3D view (build the console's page)\n";
    writeReport(work, report);
    cell::writeJobSummary(work / "summary.json", cell::summarise(out.filename().string(), request, job, since(start)));
    geometry::replaceFolder(work, out);
    std::cout << "robot: " << setup.robot->name() << " (" << setup.task.robot.string() << ")\n"
              << "surfaces: " << cell.scene.support_surfaces.size() << " (" << surfacesOf(cell.scene) << ")\n"
              << "style: " << result.plan.style << ", re-grasps: " << result.stats.regrasps << "\n"
              << "planning time: " << fixed(job.planning_s) << " s, motion time: " << fixed(job.executed->motion_time)
              << " s\n"
              << cell::placementOutcome(job) << "\n"
              << "outputs in " << in.out << " (report.html, summary.json)\n"
              << "total " << fixed(since(start)) << " s\n";
    return 0;
  } catch (...) {
    std::error_code ec;
    fs::remove_all(work, ec);  // whatever went wrong, nothing half-written stays
    throw;
  }
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<RunInput>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole job: perceive a dataset, plan the task in it, execute on hironx-sim, report");
  cmd->add_option("--dataset", in->dataset, "depth dataset of the cell (a TUM folder, PCD, depth PNG or ROS bag)")
      ->capture_default_str();
  addBagTopicOptions(*cmd, in->dataset_options.depth_topic, in->dataset_options.info_topic);
  cmd->add_option(
         "--task", in->task,
         "task.json: robot, object, its initial pose and the target (its scene is replaced by the perceived one)")
      ->capture_default_str();
  cmd->add_option("--target", in->target,
                  "surface=ID,x=X,y=Y[,yaw=DEG][,down=+z]: overrides the task's target (a surface not in the "
                  "perceived scene means the one under the point)");
  cmd->add_option("--out", in->out,
                  "output folder, written whole when the run succeeds; a non-empty one only with --force")
      ->capture_default_str();
  cmd->add_flag("--force", in->force, "replace a non-empty --out folder (as a whole, once the run succeeded)");
  cmd->add_option("--time-scale", in->time_scale, "simulated controller's speed-up")
      ->capture_default_str()
      ->check(finiteNumberIn(kTimeScaleRange));
  cmd->add_option("--seed", in->seed, "planner seed (default: the task's)")->check(seedRange());
  cmd->add_option("--robot-at", in->robot_at,
                  "auto: for a dataset without a camera pose, a virtual HiroNX in front of its largest "
                  "table (the task's own target is dropped: --target, or a free spot is chosen)");
  cmd->add_option("--object", in->object,
                  "auto: move the perceived object the robot can best grasp; ID: the perceived object of that id "
                  "(scene.json objects); default: the task's object (under --robot-at auto, put on a free spot)");
  cmd->add_option("--object-mass", in->object_mass, "kg of the perceived object (default: 0.5, assumed)")
      ->check(finiteNumberIn(kObjectMassRange));
  cmd->add_option("--object-mesh", in->object_mesh,
                  "the perceived object's known model (STL, OBJ, PLY): registered to what was seen of it (ICP), a "
                  "poor fit refused, then planned with");
  cmd->add_option("--object-scale", in->object_scale, "the model's units to metres (0.001 for millimetres)")
      ->capture_default_str()
      ->check(finiteNumberIn(geometry::NumberRange{1e-6, 1e3}));
  cmd->add_option("--controller", in->controller,
                  "HOST:PORT of a running controller to execute on instead of starting hironx-sim, "
                  "or ros: the cell's ROS interface at ROS_MASTER_URI (names from cell.yaml's ros:)");
  cmd->add_option("--robot", in->robot, "a robot of the datasets by name (hironx, nextage; default: the task's)");
  addUnknownOption(*cmd, in->unknown);
  cmd->add_option("--config", in->config, "cell.yaml with the cell's settings (flags override it)");
  cmd->add_option("--time-limit", in->time_limit, "planner seconds (default: the task's)")
      ->check(finiteNumberIn(kTimeLimitRange));
  cmd->add_option("--safety-factor", in->timing.safety_factor,
                  "scale on every velocity cap (the joints' real limits and --max-velocity), squared on the "
                  "accelerations: the motion takes 1/f as long")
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

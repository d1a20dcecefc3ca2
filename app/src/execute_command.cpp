#include "execute_command.h"

#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "cell/cell_controller.h"
#include "cell_config.h"
#include "configuration_input.h"
#include "execution/bag_export.h"
#include "execution/dry_run_controller.h"
#include "execution/executor.h"
#include "execution/pos_file.h"
#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/robot_loader.h"
#include "planning/plan.h"
#include "report.h"

namespace cellplan::app {
namespace {

struct ExecuteInput {
  std::string plan;
  std::string robot = defaultRobotPath();
  bool dry_run = false;
  std::string controller;
  bool ros = false;    // the cell's ROS interface (ROS_MASTER_URI; names from --config's ros:)
  std::string config;  // cell.yaml, for the ROS names
  std::string export_pos;
  std::string export_bag;
  std::string log;
  std::string trajectory;
  std::string resume_from;  // a step number, "auto", or empty: not resuming
  std::string scene;        // the cell to check against, when the plan names none (or another)
  bool force = false;
  double safety_factor = 1.0;
  double max_velocity = 1.0;
  double max_acceleration = 1.5;
};

// The export's files appear whole or not at all: written to a temporary sibling, moved into
// place; an existing folder with anything in it is replaced only when asked (--force).
int exportPos(const execution::MotionChecker& checker, const planning::Plan& plan, const std::filesystem::path& folder,
              const execution::TimingLimits& limits, const std::string& shown) {
  const std::filesystem::path work = geometry::temporarySibling(folder);
  try {
    std::filesystem::create_directories(work);
    const execution::PosExport written = execution::writePosFiles(work, checker, plan, limits);
    geometry::replaceFolder(work, folder);
    if (!written.lowered.empty()) {
      std::cout << "note: timed slower than the caps on";
      for (const auto& joint : written.lowered) std::cout << " " << joint;
      std::cout << " (real limit / " << execution::kHoffArbibPeak
                << "): hrpsys plays each line to rest, peaking at that much over the line's mean speed\n";
    }
    std::cout << written.patterns << " .pos files, " << std::fixed << std::setprecision(2) << written.motion_s
              << " s of motion, written to " << shown
              << " (play.py plays them with the hand calls between; sequence.txt lists the order)\n";
    return 0;
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(work, ec);
    throw;
  }
}

// The step --resume-from names: none when not resuming or when it says auto.
std::optional<std::size_t> givenStep(const ExecuteInput& in, const planning::Plan& plan) {
  if (in.resume_from.empty() || in.resume_from == "auto") return std::nullopt;
  std::size_t step = 0, used = 0;
  try {
    step = std::stoul(in.resume_from, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != in.resume_from.size() || in.resume_from[0] == '-')
    throw geometry::InputError("--resume-from " + in.resume_from + ": expected a step number or auto");
  if (step >= plan.steps.size()) {
    throw geometry::InputError("--resume-from " + in.resume_from + ": the plan has " +
                               std::to_string(plan.steps.size()) + " steps (0 to " +
                               std::to_string(plan.steps.size() - 1) + ")");
  }
  return step;
}

// --resume-from auto: the step the robot is on, read from the controller.
std::size_t stepOfRobot(const execution::MotionChecker& checker, const planning::Plan& plan,
                        execution::Controller& controller, const execution::ExecutionOptions& options,
                        const execution::TimingLimits& limits) {
  std::size_t nearest = 0;
  double off = 0.0;
  const auto on = execution::stepAt(checker.robot(), plan, controller.jointAngles(), limits, options.sample_period,
                                    options.resume_distance, &nearest, &off);
  if (!on) {
    throw geometry::InputError("--resume-from auto: the robot is on no step of the plan (nearest: step " +
                               std::to_string(nearest) + ", " + std::to_string(off) + " rad away)");
  }
  std::cerr << "resuming from step " << *on << ", where the robot is\n";
  return *on;
}

// The controller the command runs on: hironx-sim at --controller, or the cell's ROS interface.
// timeout_s: how long a connection may take (a fresh one after a fault is given little).
std::unique_ptr<execution::Controller> connect(const ExecuteInput& in, const geometry::RobotModel& robot,
                                               double timeout_s) {
  cell::ControllerChoice choice;
  choice.address = in.ros ? "ros" : in.controller;
  if (in.ros && !in.config.empty()) choice.ros = readCellSettings(in.config).ros;
  return cell::CellController(choice).connect(robot, timeout_s);
}

// After a lost connection the executor could not see the stop: a fresh connection looks.
// Returns whether it saw the arms still, and what it saw.
std::pair<bool, std::string> observeStop(const ExecuteInput& in, const geometry::RobotModel& robot) {
  try {
    const auto fresh = connect(in, robot, 2.0);
    if (execution::armsStill(*fresh))
      return {true, "a new connection sees the arms still (the controller stopped them)"};
    return {false, "a new connection sees the arms STILL MOVING: use the emergency stop"};
  } catch (const execution::ControllerError& e) {
    return {false, std::string("the controller cannot be reached to see whether the arms stopped (") + e.what() +
                       "): check the robot"};
  }
}

// --export-bag: the plan, checked, as a bag an RViz user replays (bag_export.h).
void exportBag(const execution::MotionChecker& checker, const planning::Plan& plan,
               const execution::TimingLimits& limits, const std::string& file) {
  std::vector<Eigen::Vector3d> object_path;
  if (plan.object) object_path = objectPath(checker.robot(), plan, plan.object->initial);
  const double total = execution::writePlanBag(file, checker, plan, limits, object_path);
  std::cout << "bag written to " << file << ": " << plan.steps.size() << " steps, " << std::fixed
            << std::setprecision(2) << total << " s of motion (" << execution::kBagTrajectoryTopic << ", "
            << execution::kBagDisplayTopic << " for " << checker.robot().name()
            << (object_path.empty() ? "; the plan names no object: no object path"
                                    : std::string(", ") + execution::kBagObjectTopic)
            << ")\n";
}

int execute(const ExecuteInput& in) {
  const int modes = int(in.dry_run) + int(!in.export_pos.empty()) + int(!in.controller.empty()) + int(in.ros);
  if (modes > 1 || (modes == 0 && in.export_bag.empty())) {
    throw geometry::InputError(
        "give one of --controller HOST:PORT, --ros, --dry-run or --export-pos DIR (or --export-bag alone)");
  }
  if (!in.config.empty() && !in.ros) throw geometry::InputError("--config: only --ros reads the cell's settings here");
  const auto robot = geometry::loadRobot(in.robot);
  planning::Plan plan = planning::readPlan(in.plan, *robot);
  if (!in.scene.empty()) plan.scene = in.scene;
  const execution::MotionChecker checker = execution::MotionChecker::forPlan(robot, plan);
  if (!checker.checksCell())
    std::cerr << "note: the plan names no scene: its motion is checked for limits and self-collision only (--scene "
                 "gives the cell)\n";
  execution::ExecutionOptions options;
  options.timing.safety_factor = in.safety_factor;
  options.timing.max_velocity = in.max_velocity;
  options.timing.max_acceleration = in.max_acceleration;
  const execution::TimingLimits limits = execution::timingLimits(*robot, options.timing);
  const std::optional<std::size_t> given = givenStep(in, plan);
  const std::filesystem::path export_folder =
      in.export_pos.empty() ? std::filesystem::path()
                            : geometry::checkOutputFolder(in.export_pos, in.force, "--export-pos");
  const auto refused = [](const execution::ControllerError& e) {
    std::cout << "refused: " << e.what() << "\nnothing written or sent\n";
    return 1;
  };
  try {
    if (!in.trajectory.empty()) {
      execution::writeTrajectory(in.trajectory, checker, plan, limits);
      std::cout << "trajectory written to " << in.trajectory << "\n";
    }
    if (!in.export_bag.empty()) exportBag(checker, plan, limits, in.export_bag);
    if (!export_folder.empty()) return exportPos(checker, plan, export_folder, limits, in.export_pos);
    if (modes == 0) return 0;
  } catch (const execution::ControllerError& e) {
    return refused(e);
  }

  std::ofstream log_file;
  if (!in.log.empty()) {
    log_file.open(in.log, std::ios::app);
    if (!log_file) throw geometry::InputError(in.log + ": cannot open the log");
  }
  std::unique_ptr<execution::Controller> controller;
  if (in.dry_run) {
    // The dry run starts where the step to run does, as a robot sent there would.
    controller = std::make_unique<execution::DryRunController>(*robot, plan.steps[given.value_or(0)].path.front());
  } else {
    try {
      controller = connect(in, *robot, 120.0);
    } catch (const execution::ControllerError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  options.resume = !in.resume_from.empty();
  try {
    options.resume_from = given            ? *given
                          : options.resume ? stepOfRobot(checker, plan, *controller, options, limits)
                                           : 0;
  } catch (const execution::ControllerError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const auto result =
      execution::executePlan(checker, plan, *controller, options, execution::jsonLog([&](const std::string& line) {
                               std::cout << line << "\n";
                               if (log_file) log_file << line << std::endl;  // flushed per step: nothing is lost
                             }));
  if (result.refused) {
    std::cerr << "refused: " << result.reason << "\nnothing was sent to the robot\n";
    return 1;
  }
  if (!result.ok) {
    bool confirmed = result.stop_confirmed;
    std::string stop = result.stop;
    if (!confirmed && !in.dry_run) {
      const auto [seen, how] = observeStop(in, *robot);
      confirmed = seen, stop += "; " + how;
    }
    std::cerr << "execution stopped at step " << *result.failed_step << ": " << result.reason << "\n"
              << (confirmed ? "" : "STOP NOT CONFIRMED: ") << stop << "\n"
              << "continue with --resume-from " << *result.failed_step << " (or auto) once the cause is cleared\n";
    return 1;
  }
  std::cout << "plan done: " << result.steps_done - options.resume_from << " steps, " << std::fixed
            << std::setprecision(2) << result.motion_time << " s of motion" << (in.dry_run ? " (dry run)" : "") << "\n";
  return 0;
}

}  // namespace

void addExecuteCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<ExecuteInput>();
  CLI::App* cmd = app.add_subcommand(
      "execute", "Run a plan on a controller (hironx-sim) or as a dry run, or export .pos files for the real one");
  cmd->add_option("PLAN", in->plan, "plan.json")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", in->robot, "Robot description")->capture_default_str();
  cmd->add_option("--controller", in->controller, "Run on the controller at HOST:PORT (hironx-sim)");
  cmd->add_flag("--ros", in->ros,
                "Run on the cell's ROS interface (hrpsys_ros_bridge or hironx-sim --ros) at ROS_MASTER_URI");
  cmd->add_option(
         "--config", in->config,
         "cell.yaml whose ros: section names the cell's action servers, hand services and joint states (with --ros)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--export-bag", in->export_bag,
                  "Write the plan as a ROS bag (JointTrajectory, DisplayTrajectory, the object's path as markers), "
                  "once it passes the motion check")
      ->check(outputFile());
  cmd->add_flag("--dry-run", in->dry_run,
                "Check the plan (limits, self-collision, the cell) and every command as a controller would, and log, "
                "without one");
  cmd->add_option("--export-pos", in->export_pos,
                  "Write one .pos file per step (and sequence.txt, trajectory.json) to this folder, once the plan "
                  "passes the motion check");
  cmd->add_option("--trajectory", in->trajectory, "Also write the timed trajectory (trajectory.json) here")
      ->check(outputFile());
  cmd->add_option("--log", in->log, "Append the execution log (JSON lines, flushed per step) to this file");
  cmd->add_option(
      "--resume-from", in->resume_from,
      "After a fault: the step to go on from (where the robot stopped on it), or auto (the step the robot is on)");
  cmd->add_option("--scene", in->scene, "scene.json to check the motion against (default: the plan's own)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--force", in->force, "--export-pos: replace a folder that is not empty");
  cmd->add_option("--safety-factor", in->safety_factor,
                  "Scale on every velocity cap (the joints' real limits and --max-velocity), squared on the "
                  "accelerations: the motion takes 1/f as long")
      ->capture_default_str()
      ->check(finiteNumberIn(kSafetyFactorRange));
  cmd->add_option("--max-velocity", in->max_velocity, "rad/s cap for revolute joints")
      ->capture_default_str()
      ->check(finiteNumberIn(kMaxVelocityRange));
  cmd->add_option("--max-acceleration", in->max_acceleration, "rad/s^2 for revolute joints")
      ->capture_default_str()
      ->check(finiteNumberIn(kMaxAccelerationRange));
  cmd->callback([in, &exit_code] { exit_code = execute(*in); });
}

}  // namespace cellplan::app

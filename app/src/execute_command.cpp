#include "execute_command.h"

#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cell_config.h"
#include "configuration_input.h"
#include "execution/dry_run_controller.h"
#include "execution/executor.h"
#include "execution/pos_file.h"
#include "execution/simulator_client.h"
#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/robot_loader.h"
#include "planning/plan.h"

namespace cellplan::app {
namespace {

struct ExecuteInput {
  std::string plan;
  std::string robot = defaultRobotPath();
  bool dry_run = false;
  std::string controller;
  std::string export_pos;
  std::string log;
  std::string trajectory;
  std::size_t resume_from = 0;
  double safety_factor = 1.0;
  double max_velocity = 1.0;
  double max_acceleration = 1.5;
};

// One .pos file per step (the hands move between them, by setHandWidth), and a list of what to
// play in order.
int exportPos(const geometry::RobotModel& robot, const planning::Plan& plan, const ExecuteInput& in,
              const execution::TimingLimits& limits) {
  std::filesystem::create_directories(in.export_pos);
  std::ostringstream order;
  order << "# step file duration_s hand_commands\n";
  double total = 0.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const auto& step = plan.steps[i];
    const auto timed = execution::parameterize(step.path, limits);
    std::ostringstream name;
    name << "step_" << std::setw(2) << std::setfill('0') << i << "_" << planning::toString(step.kind);
    execution::writePos(std::filesystem::path(in.export_pos) / (name.str() + ".pos"), robot, timed, 0.05);
    order << i << " " << name.str() << " " << timed.duration();
    for (const auto& arm : robot.arms()) {
      if (!arm.hand) continue;
      const auto& hand = robot.groups()[*arm.hand];
      const double before = step.path.front()[hand.variables.front()], after = step.path.back()[hand.variables.front()];
      if (std::abs(after - before) > 1e-9) order << " " << hand.name << "=" << 2000 * after << "mm";
    }
    order << "\n";
    total += timed.duration();
  }
  geometry::writeFileAtomically(std::filesystem::path(in.export_pos) / "sequence.txt", order.str());
  std::cout << plan.steps.size() << " .pos files, " << std::fixed << std::setprecision(2) << total
            << " s of motion, written to " << in.export_pos << " (sequence.txt lists the order and the hand commands)\n";
  return 0;
}

int execute(const ExecuteInput& in) {
  if (int(in.dry_run) + int(!in.export_pos.empty()) + int(!in.controller.empty()) != 1) {
    throw geometry::InputError("give one of --controller HOST:PORT, --dry-run or --export-pos DIR");
  }
  const auto robot = geometry::loadRobot(in.robot);
  const planning::Plan plan = planning::readPlan(in.plan, *robot);
  if (in.resume_from >= plan.steps.size()) {
    throw geometry::InputError("--resume-from " + std::to_string(in.resume_from) + ": the plan has " +
                               std::to_string(plan.steps.size()) + " steps (0 to " + std::to_string(plan.steps.size() - 1) + ")");
  }
  execution::ExecutionOptions options;
  options.timing.safety_factor = in.safety_factor;
  options.timing.max_velocity = in.max_velocity;
  options.timing.max_acceleration = in.max_acceleration;
  options.resume_from = in.resume_from;
  const execution::TimingLimits limits = execution::timingLimits(*robot, options.timing);
  if (!in.trajectory.empty()) {
    execution::writeTrajectory(in.trajectory, *robot, plan, limits);
    std::cout << "trajectory written to " << in.trajectory << "\n";
  }
  if (!in.export_pos.empty()) {
    std::filesystem::create_directories(in.export_pos);
    execution::writeTrajectory(std::filesystem::path(in.export_pos) / "trajectory.json", *robot, plan, limits);
    return exportPos(*robot, plan, in, limits);
  }

  std::ofstream log_file;
  if (!in.log.empty()) {
    log_file.open(in.log, std::ios::app);
    if (!log_file) throw geometry::InputError(in.log + ": cannot open the log");
  }
  // Dry run: the controller starts where the step to run does, as a robot sent there would.
  std::unique_ptr<execution::Controller> controller;
  if (in.dry_run) {
    controller = std::make_unique<execution::DryRunController>(*robot, plan.steps[in.resume_from].path.front());
  } else {
    try {
      controller = std::make_unique<execution::SimulatorClient>(*robot, in.controller);
    } catch (const execution::ControllerError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  const auto result = execution::executePlan(*robot, plan, *controller, options, [&](const std::string& line) {
    std::cout << line << "\n";
    if (log_file) log_file << line << std::endl;  // flushed per step: nothing is lost
  });
  if (!result.ok) {
    std::cerr << "execution stopped at step " << *result.failed_step << ": " << result.reason
              << "\nboth arms stopped; continue with --resume-from " << *result.failed_step << "\n";
    return 1;
  }
  std::cout << "plan done: " << result.steps_done - in.resume_from << " steps, " << std::fixed << std::setprecision(2)
            << result.motion_time << " s of motion" << (in.dry_run ? " (dry run)" : "") << "\n";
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
  cmd->add_flag("--dry-run", in->dry_run, "Validate every command against the limits and log, without a controller");
  cmd->add_option("--export-pos", in->export_pos, "Write one .pos file per step (and sequence.txt) to this folder");
  cmd->add_option("--trajectory", in->trajectory, "Also write the timed trajectory (trajectory.json) here")->check(outputFile());
  cmd->add_option("--log", in->log, "Append the execution log (JSON lines, flushed per step) to this file");
  cmd->add_option("--resume-from", in->resume_from, "First step to run (after a fault)")->check(finiteNumberIn(0, 1e6));
  cmd->add_option("--safety-factor", in->safety_factor, "Scale on the real joint velocity limits")
      ->capture_default_str()->check(finiteNumberIn(kSafetyFactorRange));
  cmd->add_option("--max-velocity", in->max_velocity, "rad/s cap for revolute joints")->capture_default_str()->check(finiteNumberIn(kMaxVelocityRange));
  cmd->add_option("--max-acceleration", in->max_acceleration, "rad/s^2 for revolute joints")->capture_default_str()->check(finiteNumberIn(kMaxAccelerationRange));
  cmd->callback([in, &exit_code] { exit_code = execute(*in); });
}

}  // namespace cellplan::app

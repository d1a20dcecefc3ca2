#pragma once
// cell.yaml: a cell's settings in one file, read by `cellplan run` and `cellplan ui` (a flag on
// the command line wins over the file). `out` and `target` are run's: the console keeps its
// records in its own --out and takes the target from the operator. Paths in it are relative to
// the file; an unknown setting is refused by name.
//
//   dataset: ../../recordings/paper_cell     # the recording to perceive
//   task: ../../tasks/task1.json             # robot, object, its initial pose, the target
//   datasets: ../../recordings               # ui: the folder the operator picks recordings from
//   tasks: {tray_cell: ../../tasks/task3.json}  # ui: the task of each recording by its name
//   robot: nextage                           # a robot of datasets/robots by name (default: the task's, HiroNX)
//   target, out, time_scale, seed, robot_at, controller,
//   planner: {seed, time_limit}, limits: {safety_factor, max_velocity}, note, format, version
//   ros: {actions: {rarm: /rarm_controller/follow_joint_trajectory_action, ...},   # the real cell's
//         hands: {rhand: /rhand/set_hand_width, ...}, joint_states: /joint_states}  # (ros_controller.h)

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "cell/cell_controller.h"
#include "geometry/input_checks.h"
#include "planning/task.h"

namespace cellplan::app {

// The ranges of the numbers cell.yaml and the command line share; both refuse a value outside.
inline constexpr geometry::NumberRange kTimeScaleRange{0.01, 1000};  // simulated seconds per real second
inline constexpr geometry::NumberRange kTimeLimitRange = planning::kPlannerTimeLimit;  // planner seconds
inline constexpr geometry::NumberRange kSafetyFactorRange{0.01, 1};  // on every velocity cap (squared on accelerations)
inline constexpr geometry::NumberRange kMaxVelocityRange{0.01, 10};  // rad/s; HiroNX joints reach ~3
inline constexpr geometry::NumberRange kMaxAccelerationRange{0.01, 50};  // rad/s^2
inline constexpr geometry::NumberRange kObjectMassRange{1e-3, 100};      // kg, as task.json's mass

struct CellSettings {
  std::optional<std::string> dataset, task, target, out, robot_at, controller, datasets;
  std::optional<std::string> robot;          // a name (robotPathNamed), checked when read
  std::map<std::string, std::string> tasks;  // recording name -> task file
  std::optional<double> time_scale, time_limit, safety_factor, max_velocity;
  std::optional<std::uint64_t> seed;
  cell::RosNames ros;  // ros: the names of the cell's ROS interface
};

// Throws InputError naming the file and the setting.
CellSettings readCellSettings(const std::filesystem::path& file);

}  // namespace cellplan::app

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
//   target, out, time_scale, seed, robot_at, controller,
//   planner: {seed, time_limit}, limits: {safety_factor, max_velocity}, note, format, version

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace cellplan::app {

struct CellSettings {
  std::optional<std::string> dataset, task, target, out, robot_at, controller, datasets;
  std::map<std::string, std::string> tasks;  // recording name -> task file
  std::optional<double> time_scale, time_limit, safety_factor, max_velocity;
  std::optional<std::uint64_t> seed;
};

// Throws InputError naming the file and the setting.
CellSettings readCellSettings(const std::filesystem::path& file);

}  // namespace cellplan::app

#include "ui_command.h"

#include "cell_config.h"
#include "configuration_input.h"
#include "console/console.h"
#include "geometry/errors.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;

struct UiInput {
  std::string config = defaultCellConfigPath();
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string datasets, dataset, out = "out/ui", web;
  std::optional<double> time_scale;
  std::string controller;
  std::size_t max_body = 64 * 1024;
};

console::ConsoleOptions consoleOptions(const UiInput& in) {
  const CellSettings s = in.config.empty() ? CellSettings{} : readCellSettings(in.config);
  console::ConsoleOptions o;
  o.host = in.host;
  o.port = in.port;
  o.datasets =
      !in.datasets.empty() ? in.datasets : s.datasets.value_or(fs::path(defaultRecordingPath()).parent_path().string());
  if (!fs::is_directory(o.datasets))
    throw geometry::InputError(o.datasets.string() + ": the datasets folder is not a folder");
  // The recording to start with, by its name under the datasets folder.
  const std::string start = !in.dataset.empty() ? in.dataset : s.dataset.value_or(defaultRecordingPath());
  if (fs::path(start).is_absolute() || fs::exists(start)) {
    std::error_code ec;
    const fs::path relative = fs::relative(fs::weakly_canonical(start), fs::weakly_canonical(o.datasets), ec);
    if (ec || relative.empty() || *relative.begin() == "..")
      throw geometry::InputError(start + ": the start recording is not in the datasets folder " + o.datasets.string());
    o.dataset = relative.generic_string();
  } else {
    o.dataset = start;
  }
  o.task = s.task.value_or(defaultTaskPath());
  for (const auto& [name, task] : s.tasks) o.tasks[name] = task;
  if (s.robot) o.robot = robotPathNamed(*s.robot);
  o.out = in.out;
  o.web = !in.web.empty() ? fs::path(in.web) : fs::path(siblingProgram("web"));
  o.robot_at = s.robot_at.value_or("auto");
  o.time_scale = in.time_scale.value_or(s.time_scale.value_or(1.0));
  o.seed = s.seed;
  o.time_limit = s.time_limit;
  o.timing.safety_factor = s.safety_factor.value_or(o.timing.safety_factor);
  o.timing.max_velocity = s.max_velocity.value_or(o.timing.max_velocity);
  o.max_body = in.max_body;
  o.simulator = siblingProgram("hironx-sim");
  o.controller = !in.controller.empty() ? in.controller : s.controller.value_or("");
  return o;
}

}  // namespace

void addUiCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<UiInput>();
  CLI::App* cmd = app.add_subcommand(
      "ui", "The operator console: a local web page to see the cell, pick a target, plan, watch and execute");
  cmd->add_option("--config", in->config,
                  "cell.yaml: datasets folder, start recording, tasks, time scale, planner, limits (\"\": none)")
      ->capture_default_str();
  cmd->add_option("--host", in->host, "address to listen on (loopback unless told otherwise)")->capture_default_str();
  cmd->add_option("--port", in->port, "port (0: any free one, printed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--datasets", in->datasets,
                  "the folder the operator picks recordings from (default: the config's, else datasets/recordings)");
  cmd->add_option("--dataset", in->dataset, "the recording perceived at start, by its name in the datasets folder");
  cmd->add_option("--out", in->out, "where every perception, plan and execution log is kept")->capture_default_str();
  cmd->add_option("--time-scale", in->time_scale, "hironx-sim's speed-up (default: the config's, else 1)")
      ->check(finiteNumberIn(kTimeScaleRange));
  cmd->add_option("--max-body", in->max_body, "bytes a request body may have (1 to 64 MiB)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{64} << 20));
  cmd->add_option(
      "--controller", in->controller,
      "HOST:PORT of a running controller to execute on (default: the config's, else a hironx-sim of its own)");
  cmd->add_option("--web", in->web, "the built page's folder (default: web/ beside this program)");
  cmd->callback([in, &exit_code] { exit_code = console::runConsole(consoleOptions(*in)); });
}

}  // namespace cellplan::app

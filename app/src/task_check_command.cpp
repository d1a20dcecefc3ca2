#include "task_check_command.h"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "task_check.h"

namespace cellplan::app {
namespace {

using nlohmann::json;

struct TaskCheckInput {
  std::string task;
  bool json = false;
};

std::string counts(const ArmCounts& arms, const char* unit) {
  std::ostringstream out;
  const char* sep = "";
  for (const auto& [arm, n] : arms) out << sep << arm << " " << n << " " << unit, sep = ", ";
  return out.str();
}

void printText(const TaskCheck& c) {
  std::cout << "task " << c.task << ": " << c.grasps << " grasps\n";
  std::cout << "start: "
            << (c.start.surface ? "rests on '" + *c.start.surface + "'" : std::string("rests on no surface"));
  if (c.start.stable_pose) std::cout << " in stable pose " << *c.start.stable_pose;
  std::cout << ", " << (c.start.clear_of_cell ? "clear of the cell" : "in collision with the cell") << ", "
            << (c.start.clear_of_robot ? "clear of the robot at home" : "in collision with the robot at home")
            << "; reached by " << counts(c.start_arms, "grasp(s)") << "\n";
  if (c.targets == 0)
    std::cout << "target: no placement (" << c.no_target_reason << ")\n";
  else
    std::cout << "target: " << c.targets << " candidate placements, " << c.targets_clear
              << " clear of the robot at home; reached by " << counts(c.target_arms, "of them") << "\n";
  if (c.reachable())
    std::cout << "reachable: start and target"
              << (c.needsChangeOfHands() ? " (by different arms: a change of hands)" : "") << "\n";
  for (const std::string& p : c.problems) std::cout << "problem: " << p << "\n";
}

void printJson(const TaskCheck& c) {
  const json start = {{"surface", c.start.surface ? json(*c.start.surface) : json(nullptr)},
                      {"stable_pose", c.start.stable_pose ? json(*c.start.stable_pose) : json(nullptr)},
                      {"clear_of_cell", c.start.clear_of_cell},
                      {"clear_of_robot", c.start.clear_of_robot},
                      {"arms", c.start_arms}};
  json target = {{"candidates", c.targets}, {"clear_of_robot", c.targets_clear}, {"arms", c.target_arms}};
  if (c.targets == 0) target["no_target_reason"] = c.no_target_reason;
  const json out = {{"task", c.task},
                    {"grasps", c.grasps},
                    {"home_clear", c.home_clear},
                    {"start", start},
                    {"target", target},
                    {"reachable", c.reachable()},
                    {"change_of_hands", c.needsChangeOfHands()},
                    {"problems", c.problems}};
  std::cout << out.dump(1) << "\n";
}

int check(const TaskCheckInput& in) {
  const TaskCheck c = checkTask(planning::readTask(in.task));
  in.json ? printJson(c) : printText(c);
  return c.reachable() ? 0 : 1;
}

}  // namespace

void addTaskCommands(CLI::App& app, int& exit_code) {
  CLI::App* task = app.add_subcommand("task", "Inspect a task (task.json)");
  task->require_subcommand(1);
  auto in = std::make_shared<TaskCheckInput>();
  CLI::App* cmd = task->add_subcommand(
      "check",
      "Whether the object rests clear on a support surface at its start, and which arms reach it there and at the "
      "target's candidate placements, lifting it off (exit 0: some arm reaches each, 1: not, with the reason)");
  cmd->add_option("task", in->task, "task.json")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", in->json, "print the answer as JSON");
  cmd->callback([in, &exit_code] { exit_code = check(*in); });
}

}  // namespace cellplan::app

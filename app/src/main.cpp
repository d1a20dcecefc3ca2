// cellplan: from recorded depth data of a HiroNX cell to executed pick-and-place motions.
// Exit codes: 0 done, 1 a negative answer (unreachable, in collision, no plan), 2 bad input.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <string>

#include "batch_command.h"
#include "bench_command.h"
#include "execute_command.h"
#include "geometry/errors.h"
#include "object_commands.h"
#include "perceive_command.h"
#include "plan_command.h"
#include "robot_commands.h"
#include "run_command.h"
#include "task_check_command.h"
#include "ui_command.h"

int main(int argc, char** argv) {
  // Depth frames and clouds are megabytes each and made and freed frame after frame: kept in the
  // heap instead of handed back to the kernel, they are not page-faulted in again each time
  // (measured: one frame to support surfaces 52 ms -> 23 ms on this kind of virtual machine).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"cellplan: dual-arm manipulation planning for a HiroNX cell"};
  app.require_subcommand(1);
  int exit_code = 0;
  cellplan::app::addRobotCommands(app, exit_code);
  cellplan::app::addPerceiveCommand(app, exit_code);
  cellplan::app::addObjectCommands(app, exit_code);
  cellplan::app::addPlanCommand(app, exit_code);
  cellplan::app::addTaskCommands(app, exit_code);
  cellplan::app::addRunCommand(app, exit_code);
  cellplan::app::addBatchCommand(app, exit_code);
  cellplan::app::addBenchCommand(app, exit_code);
  cellplan::app::addExecuteCommand(app, exit_code);
  cellplan::app::addUiCommand(app, exit_code);
  // A first word that is no command: say so and list them (CLI11 would only ask for a subcommand).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    bool known = false;
    std::string commands;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->check_name(word);
      commands += (commands.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "error: unknown command '" << word << "'; the commands are: " << commands
                << " (cellplan --help, cellplan COMMAND --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const cellplan::geometry::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the file system refuses (too long, no permission, a file where a
    // folder must be): theirs to fix, and the message names it.
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  return exit_code;
}

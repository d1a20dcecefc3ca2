#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan robot info|fk|ik|check|self-collision|reach`. The chosen command's exit code is
// written to exit_code when it runs (0 done, 1 a negative answer such as "unreachable").
void addRobotCommands(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

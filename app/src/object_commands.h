#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan grasps OBJECT` and `cellplan placements OBJECT --scene scene.json`.
void addObjectCommands(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan task check TASK.json [--json]`: whether the object rests clear on a support surface
// at its start, and which arms reach it there and at the target's candidate placements (what a
// suite keeps a task for). Exit 0 when some arm reaches each, 1 (with the reason) when not.
void addTaskCommands(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

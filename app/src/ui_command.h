#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan ui`: the operator console, a local web page (console/include/console/console.h).
void addUiCommand(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

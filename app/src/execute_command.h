#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan execute plan.json (--dry-run | --export-pos DIR) [--log FILE] [--resume-from STEP]`.
void addExecuteCommand(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

#pragma once

#include <CLI/CLI.hpp>

namespace cellplan::app {

// `cellplan batch SOURCES... --out DIR`: many cell jobs, each in its own process (batch_command.cpp).
void addBatchCommand(CLI::App& app, int& exit_code);

}  // namespace cellplan::app

#pragma once

#include <CLI/CLI.hpp>

namespace carbench::app {

void registerCommands(CLI::App& app);
int runSelected(CLI::App& app);

}  // namespace carbench::app

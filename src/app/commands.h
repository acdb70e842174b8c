#pragma once

#include <string_view>

#include <CLI/CLI.hpp>

namespace carbench::app {

inline constexpr std::string_view kVersion = "0.1.0";

void registerCommands(CLI::App& app);
int runSelected(CLI::App& app);

}  // namespace carbench::app

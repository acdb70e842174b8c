// carbench: the command line. Each subcommand is a thin layer over the libraries.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "carbench: simulation and benchmarking harness for small differential-drive robot cars.\n"
      "Exit codes: 0 success, 1 a criterion failed, 2 bad input or usage."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(carbench::app::kVersion));
  carbench::app::registerCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return carbench::app::runSelected(app);
  } catch (const carbench::core::ConfigError& e) {
    std::fprintf(stderr, "carbench: error: %s\n", e.what());
    return 2;
  } catch (const carbench::core::SimulationError& e) {
    std::fprintf(stderr, "carbench: simulation failed: %s\n", e.what());
    return 1;
  }
}

// carbench: the command line. Each subcommand is a thin layer over the libraries.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "scenario/results.h"

namespace {

// What escaped a command without becoming a ConfigError: the file system and the JSON reader
// refused the input (exit 2), memory ran out on an input too large (exit 2), or a bug (exit 3).
// Never an abort. The goal is that nothing reaches it.
int lastResort() {
  try {
    throw;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "carbench: error: %s\n", e.what());
    return 2;
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "carbench: error: bad JSON value: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "carbench: error: out of memory (an input asks for more than this machine has)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carbench: internal error: %s\n", e.what());
    return 3;
  } catch (...) {
    std::fprintf(stderr, "carbench: internal error: unknown exception\n");
    return 3;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "carbench: simulation and benchmarking harness for small differential-drive robot cars.\n"
      "Exit codes: 0 success, 1 a criterion failed, 2 bad input or usage, 3 internal error (a bug: please report it)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "carbench " + carbench::scenario::versionText());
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
  } catch (...) {
    return lastResort();
  }
}

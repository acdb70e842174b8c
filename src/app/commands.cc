#include "app/commands.h"

#include <filesystem>

#include <fmt/format.h>

#include "app/cli.h"
#include "app/video_options.h"
#include "core/error.h"

namespace carbench::app {

namespace fs = std::filesystem;

std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}

void checkWritable(const std::string& path) {
  const fs::path target(path);
  if (target.has_parent_path() && !fs::is_directory(target.parent_path())) {
    throw core::ConfigError(fmt::format("{}: folder {} does not exist", path, target.parent_path().string()));
  }
  if (fs::is_directory(target)) throw core::ConfigError(fmt::format("{}: is a folder, expected a file name", path));
}

void registerCommands(CLI::App& app) {
  addScenarioCommands(app);
  addSweepCommands(app);
  addGateCommands(app);
  addReportCommands(app);
#ifdef CARBENCH_WITH_RENDER
  addRenderCommands(app);
#endif
  addTuneCommands(app);
  addSimCommands(app);
#ifdef CARBENCH_WITH_SLAM
  addSlamCommands(app);
#endif
  addRosCommands(app);
  addWorldCommands(app);
}

int runSelected(CLI::App& app) {
  for (const auto& c : commands()) {
    if (c.app->parsed()) return c.run();
  }
  (void)app;
  return 2;
}

}  // namespace carbench::app

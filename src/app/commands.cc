#include "app/commands.h"

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "app/cli.h"
#include "app/video_options.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/runner.h"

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

void createOutFolder(const std::string& path) { core::createFolder(path, "--out"); }

void printRunStatus(const scenario::RunResult& r) {
  fmt::print("{} (seed {}): {}{}\n", r.scenario, r.seed, r.ok() ? "ran" : "FAILED", r.reason.empty() ? "" : ": " + r.reason);
}

void printMetricsAndCriteria(const scenario::RunResult& r) {
  for (const auto& [k, v] : r.metrics) fmt::print("  {:<26} {:.4f}\n", k, v);
  for (const auto& c : r.criteria) {
    fmt::print("  criterion {} {} {:g}: actual {:.4f} -> {}\n", c.criterion.metric, c.criterion.op == "max" ? "<=" : ">=",
               c.criterion.expected, c.actual, c.pass ? "pass" : "FAIL");
  }
}

std::vector<std::string> splitList(const std::string& text, const std::string& option, const std::string& item) {
  std::vector<std::string> out;
  std::string part;
  std::stringstream in(text);
  while (std::getline(in, part, ',')) {
    while (!part.empty() && part.front() == ' ') part.erase(0, 1);
    while (!part.empty() && part.back() == ' ') part.pop_back();
    if (part.empty()) throw core::ConfigError(fmt::format("{} '{}': an empty {}", option, text, item));
    out.push_back(part);
  }
  return out;
}

void registerCommands(CLI::App& app) {
  addScenarioCommands(app);
  addSweepCommands(app);
  addGateCommands(app);
  addReportCommands(app);
  addRenderCommands(app);
  addTuneCommands(app);
  addSimCommands(app);
  addSlamCommands(app);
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

#include "batch/baseline.h"

#include <filesystem>

#include <fmt/format.h>

#include "batch/results_folder.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/results.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

void checkBaselineTarget(const std::string& out, bool force) {
  if (out.empty()) throw core::ConfigError("baseline update: --out is required");
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!force) {
    throw core::ConfigError(fmt::format("{}: a baseline already exists; pass --force to replace it", out));
  }
  const bool empty_dir = fs::is_directory(out, ec) && fs::is_empty(out, ec);
  if (!empty_dir && !fs::is_regular_file(fs::path(out) / "baseline.json", ec)) {
    throw core::ConfigError(
        fmt::format("{}: exists and is not a baseline folder (no baseline.json); not replacing it even with --force", out));
  }
}

Json recordBaseline(const std::string& dir, const BaselineOptions& options) {
  const ResultsFolder f = loadResultsFolder(dir);
  if (f.kind != "suite") throw core::ConfigError(fmt::format("{}: a baseline is recorded from a suite folder, not a {}", dir, f.kind));
  Json cases = Json::object();
  for (const auto& c : f.cases) {
    if (!core::isFile(fs::path(c.folder) / "config.json")) {
      throw core::ConfigError(fmt::format("{}: case {} has no config.json", dir, c.id));
    }
    if (!options.keep_trajectories) {
      std::error_code ec;
      fs::remove(fs::path(c.folder) / "trajectory.csv", ec);
    }
    cases[c.id] = {{"config_sha256", c.result.value("config_sha256", std::string())},
                   {"version", c.result.value("version", std::string())},
                   {"commit", c.result.value("commit", std::string("unknown"))},
                   {"seed", c.seed},
                   {"pass", c.result.value("pass", false)}};
  }
  Json j{{"suite", f.name}, {"version", scenario::version()}, {"commit", scenario::commitId()}, {"created_from", options.suite_file}, {"cases", cases}};
  if (!options.overrides.empty()) j["overrides"] = options.overrides;
  if (options.seed >= 0) j["seed"] = options.seed;
  scenario::writeFileAtomic((fs::path(dir) / "baseline.json").string(), j.dump(2) + "\n");
  return j;
}

BaselineSummary updateBaseline(const BaselineOptions& o, const std::function<void(const std::string&)>& log) {
  checkBaselineTarget(o.out, o.force);
  if (!scenario::isSuiteFile(o.suite_file)) {
    throw core::ConfigError(fmt::format("{}: not a suite file (a baseline records a suite; see scenarios/suites/)", o.suite_file));
  }
  const scenario::Suite suite = scenario::loadSuite(o.suite_file);
  // Validate every scenario before running any: bad input fails fast and writes nothing.
  const std::vector<scenario::Scenario> scenarios = scenario::loadSuiteScenarios(suite, o.suite_file, o.overrides);
  BaselineSummary summary;
  summary.suite = suite.name;
  summary.cases = scenarios.size();
  const fs::path out(o.out);
  const fs::path partial = out.string() + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  try {
    core::createFolder(partial.string());
    std::vector<std::string> order;
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      const auto& sc = scenarios[i];
      const std::int64_t seed = o.seed >= 0 ? o.seed : sc.seed;
      const auto r = scenario::runScenario(sc, seed);
      scenario::writeRunFolder((partial / sc.name).string(), sc, r);
      summary.failed += r.pass ? 0 : 1;
      order.push_back(sc.name);
      if (log) {
        log(fmt::format("[{}/{}] {}: {}{}", i + 1, scenarios.size(), sc.name, r.pass ? "pass" : "FAIL",
                        r.reason.empty() ? "" : " (" + r.reason + ")"));
      }
    }
    scenario::writeSuiteFile(partial.string(), suite.name, order);
    if (summary.failed > 0 && !o.allow_failing) {
      fs::remove_all(partial, ec);
      return summary;
    }
    recordBaseline(partial.string(), o);
    if (core::pathExists(out)) fs::remove_all(out);
    if (out.has_parent_path()) core::createFolder(out.parent_path().string());
    fs::rename(partial, out, ec);
    if (ec) throw core::ConfigError(fmt::format("--out {}: cannot move the results there: {}", out.string(), ec.message()));
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
  summary.written = true;
  return summary;
}

}  // namespace carbench::batch

#include "batch/validate.h"

#include <algorithm>
#include <initializer_list>
#include <set>

#include <fmt/format.h>

#include "batch/gate.h"
#include "batch/sweep.h"
#include "core/error.h"
#include "core/params.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::batch {
namespace {

// Builds the stack of each distinct configuration of a sweep, up to kMaxBuiltCases of them.
std::string checkSweepCases(const Sweep& sweep, const char* kind) {
  std::set<std::string> built;
  for (const auto& c : sweep.cases) {
    if (built.size() == kMaxBuiltCases) break;
    if (!built.insert(c.config_sha256).second) continue;
    scenario::checkRunnable(loadCaseScenario(c));
  }
  const std::string what = fmt::format("{} of {} cases", kind, sweep.cases.size());
  return built.size() < sweep.cases.size() && built.size() == kMaxBuiltCases
             ? fmt::format("{}; the stacks of the first {} configurations built", what, kMaxBuiltCases)
             : what;
}

}  // namespace

std::string validateFile(const std::string& file, const std::vector<std::string>& sets) {
  const core::Json j = core::loadJsonFile(file);
  auto has = [&j](std::initializer_list<const char*> keys) {
    return j.is_object() && std::any_of(keys.begin(), keys.end(), [&j](const char* k) { return j.contains(k); });
  };
  if (has({"scenarios"}) && has({"grid", "seeds"})) return checkSweepCases(loadSweep(file, sets), "league");
  if (has({"base", "suite", "set", "grid", "random", "seeds"})) return checkSweepCases(loadSweep(file, sets), "sweep");
  if (has({"metrics", "ignore"})) {
    if (!sets.empty()) throw core::ConfigError(fmt::format("{}: a gate file takes no --set", file));
    loadGateConfig(file);
    return "gate file";
  }
  if (has({"scenarios"})) {
    const auto suite = scenario::loadSuite(file);
    for (const auto& sc : scenario::loadSuiteScenarios(suite, file, sets)) scenario::checkRunnable(sc);
    return fmt::format("suite of {}", suite.entries.size());
  }
  const auto sc = scenario::loadScenario(file, sets);
  scenario::checkRunnable(sc);
  return sc.name;
}

}  // namespace carbench::batch

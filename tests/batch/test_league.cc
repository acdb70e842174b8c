// The league (scenarios/suites/league.json): a suite with a grid and seeds is a sweep over its
// scenarios; every controller meets every scenario at both speeds with five seeds.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "batch/sweep.h"
#include "control/controller.h"
#include "core/error.h"
#include "scenario/scenario.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

TEST(League, EveryControllerMeetsEveryScenarioAtBothSpeedsWithFiveSeeds) {
  const Sweep sw = loadSweep(dataPath("scenarios/suites/league.json"));
  EXPECT_EQ(sw.base_kind, "suite");
  const auto& types = control::controllerTypes();
  std::map<std::string, std::set<std::string>> seen;  // scenario -> controllers
  std::map<std::string, int> per_pair;
  for (const auto& c : sw.cases) {
    const std::string ctl = c.params["controller.type"].get<std::string>();
    seen[c.scenario].insert(ctl);
    ++per_pair[c.scenario + "/" + ctl];
  }
  EXPECT_EQ(sw.cases.size(), 10u * types.size() * 5u);
  for (const char* s : {"standard_track", "figure_eight", "delay_stress", "low_friction", "calibration_error"}) {
    for (const std::string& name : {std::string(s), std::string(s) + "_fast"}) {
      ASSERT_TRUE(seen.count(name)) << name;
      EXPECT_EQ(seen[name].size(), types.size()) << name;
      for (const auto& t : types) EXPECT_EQ(per_pair[name + "/" + t], 5) << name << " " << t;
    }
  }
  // The fast entries really run at 0.8 m/s.
  for (const auto& c : sw.cases) {
    if (c.scenario != "figure_eight_fast" || c.seed != 1) continue;
    EXPECT_DOUBLE_EQ(loadCaseScenario(c).path.params.target_speed_mps, 0.8);
    break;
  }
}

TEST(League, PlainSuitesStayPlainAndLeaguesAreNotRunAsSuites) {
  EXPECT_FALSE(scenario::loadSuite(dataPath("scenarios/suites/smoke.json")).isLeague());
  EXPECT_TRUE(scenario::loadSuite(dataPath("scenarios/suites/league.json")).isLeague());
  EXPECT_TRUE(scenario::loadSuite(dataPath("scenarios/suites/league_smoke.json")).isLeague());
  // The smoke league: every controller, one short case each per scenario.
  const Sweep smoke = loadSweep(dataPath("scenarios/suites/league_smoke.json"));
  EXPECT_EQ(smoke.cases.size(), 2u * control::controllerTypes().size());
}

}  // namespace
}  // namespace carbench::batch

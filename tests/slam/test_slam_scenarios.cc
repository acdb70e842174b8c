#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "core/map_io.h"
#include "sim/simulator.h"
#include "sim/world_map.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "support/config_error.h"

namespace carbench::scenario {
namespace {

std::string dataPath(const std::string& rel) { return std::string(CARBENCH_TEST_DATA_DIR) + "/" + rel; }

void expectPass(const RunResult& r) {
  EXPECT_TRUE(r.ok()) << r.reason;
  for (const auto& c : r.criteria) EXPECT_TRUE(c.pass) << c.criterion.metric << " = " << c.actual;
}

// One lap of the loop corridor plus a few metres: the loop must close, truly, and the
// map-frame trajectory stay within 5 cm of the truth; the controller runs on the SLAM pose.
TEST(SlamScenario, LoopCorridorOneLapClosesTheLoop) {
  const Scenario sc = loadScenario(
      dataPath("scenarios/slam_loop_corridor.json"),
      {R"(path.segments=[{"type":"line","length_m":7.5},{"type":"arc","radius_m":0.5,"angle_rad":1.5707963267948966},{"type":"line","length_m":5.0},{"type":"arc","radius_m":0.5,"angle_rad":1.5707963267948966},{"type":"line","length_m":9.0},{"type":"arc","radius_m":0.5,"angle_rad":1.5707963267948966},{"type":"line","length_m":5.0},{"type":"arc","radius_m":0.5,"angle_rad":1.5707963267948966},{"type":"line","length_m":4.0}])",
       "duration_s=100", "localization.use_for_control=true"});
  const RunResult r = runScenario(sc, 1);
  expectPass(r);
  EXPECT_GE(r.metrics.at("loop_closures"), 1.0);
  EXPECT_EQ(r.metrics.at("loop_closure_precision"), 1.0);
  EXPECT_LT(r.metrics.at("ate_rmse_m"), 0.05);
  EXPECT_GT(r.metrics.at("map_iou"), 0.3);
}

TEST(SlamScenario, AmclOfficeShortConverges) {
  const Scenario sc = loadScenario(dataPath("scenarios/amcl_office.json"),
                                   {R"(path.segments=[{"type":"line","length_m":3.0}])", "duration_s=12"});
  const RunResult r = runScenario(sc, 1);
  expectPass(r);
  EXPECT_LE(r.metrics.at("amcl_converged_s"), 5.0);
}

// AMCL on a known map given as a map_server file (the world's exported ground truth): the
// same grid as the built-in ground truth, so the same run.
TEST(SlamScenario, AmclOnAMapFileMatchesTheGroundTruthMap) {
  const std::vector<std::string> sets = {R"(path.segments=[{"type":"line","length_m":3.0}])", "duration_s=12"};
  const Scenario plain = loadScenario(dataPath("scenarios/amcl_office.json"), sets);
  const std::string base =
      (std::filesystem::temp_directory_path() / ("carbench_test_amcl_map_" + std::to_string(::getpid()))).string();
  {
    sim::Simulator sim(plain.sim, 1);
    core::writeMapYaml(sim::worldOccupancyGrid(sim.model()), base);
  }
  std::vector<std::string> with_map = sets;
  with_map.push_back("localization.map_file=\"" + base + ".yaml\"");
  const Scenario from_file = loadScenario(dataPath("scenarios/amcl_office.json"), with_map);
  const RunResult a = runScenario(plain, 1), b = runScenario(from_file, 1);
  expectPass(b);
  EXPECT_EQ(a.metrics.at("amcl_position_rms_m"), b.metrics.at("amcl_position_rms_m"));
  EXPECT_EQ(a.metrics.at("amcl_yaw_rms_rad"), b.metrics.at("amcl_yaw_rms_rad"));
  std::filesystem::remove(base + ".yaml");
  std::filesystem::remove(base + ".pgm");
  const std::string e = test_support::errorOf(
      [&] { loadScenario(dataPath("scenarios/amcl_office.json"), {"localization.map_file=\"/nonexistent/map.yaml\""}); });
  EXPECT_NE(e.find("localization.map_file"), std::string::npos) << e;
}

TEST(SlamScenario, BadLocalizationKeysAreErrors) {
  EXPECT_THROW(loadScenario(dataPath("scenarios/slam_office.json"), {"localization.type=gmapping"}), core::ConfigError);
  EXPECT_THROW(loadScenario(dataPath("scenarios/slam_office.json"), {"localization.icp.max_iterationz=3"}),
               core::ConfigError);
  EXPECT_THROW(loadScenario(dataPath("scenarios/amcl_office.json"), {"localization.min_particles=5000"}),
               core::ConfigError);
}

}  // namespace
}  // namespace carbench::scenario

// End to end: scenarios parse strictly, the smoke suite passes, runs are deterministic, and a
// diverging simulation ends as a failed run with a reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "scenario/results.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/mujoco_util.h"
#include "support/config_error.h"

namespace carbench::scenario {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

std::string errorOf(const core::Json& j) {
  return test_support::errorOf([&] { parseScenario(j, "broken.json"); });
}

core::Json standardTrack() { return core::loadJsonFile(dataPath("scenarios/standard_track.json")); }

TEST(ScenarioFiles, EveryShippedScenarioAndSuiteValidates) {
  for (const auto& e : fs::directory_iterator(dataPath("scenarios"))) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    const Scenario s = loadScenario(e.path().string());
    EXPECT_FALSE(s.description.empty());
    EXPECT_FALSE(s.criteria.empty());
  }
  for (const auto& e : fs::directory_iterator(dataPath("scenarios/suites"))) {
    SCOPED_TRACE(e.path().string());
    ASSERT_TRUE(isSuiteFile(e.path().string()));
    for (const auto& entry : loadSuite(e.path().string()).entries) loadScenario(entry.file, entry.overrides);
  }
}

TEST(ScenarioFiles, BrokenScenariosNameTheKey) {
  core::Json j = standardTrack();
  j["controller"]["lookahed_gain"] = 0.5;
  EXPECT_NE(errorOf(j).find("lookahed_gain"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["car"]["motor"]["tau_s"] = "slow";
  EXPECT_NE(errorOf(j).find("car.motor.tau_s"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["world"]["file"] = "atlantis";
  EXPECT_NE(errorOf(j).find("atlantis"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["controller"]["type"] = "telepathy";
  EXPECT_NE(errorOf(j).find("controller.type"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["estimator"]["type"] = "oracle";
  EXPECT_NE(errorOf(j).find("estimator.type"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["criteria"]["happiness"] = {{"min", 1}};
  EXPECT_NE(errorOf(j).find("criteria.happiness"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["sensors"]["imu"]["rate_hz"] = -5;
  EXPECT_NE(errorOf(j).find("sensors.imu.rate_hz"), std::string::npos) << errorOf(j);

  j = standardTrack();
  j["colour"] = "red";
  EXPECT_NE(errorOf(j).find("colour"), std::string::npos) << errorOf(j);
}

TEST(ScenarioFiles, ResolvedConfigHasEveryDefault) {
  const Scenario s = loadScenario(dataPath("scenarios/standard_track.json"));
  EXPECT_EQ(s.resolved["car"]["motor"]["tau_s"], 0.08);
  EXPECT_EQ(s.resolved["sensors"]["jp61"]["latency_s"], 0.0123);
  EXPECT_EQ(s.resolved["controller"]["compute_latency_s"], 0.02);
  EXPECT_EQ(s.resolved["world"]["physics"]["timestep_s"], 0.001);
  // The resolved configuration is itself a valid scenario that means the same.
  const Scenario again = parseScenario(s.resolved, "resolved");
  EXPECT_EQ(again.resolved.dump(), s.resolved.dump());
}

TEST(Docs, ParameterTableIsCurrent) {
  std::ifstream in(dataPath("docs/parameters.md"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string table = core::formatParamTable(describeScenarioKeys());
  EXPECT_NE(ss.str().find(table), std::string::npos)
      << "docs/parameters.md is stale: regenerate its table with `carbench params`";
}

TEST(Docs, EveryKeyHasADefaultAndAMeaning) {
  for (const auto& row : describeScenarioKeys()) {
    EXPECT_FALSE(row.doc.empty()) << row.key;
    EXPECT_FALSE(row.default_value.empty()) << row.key;
  }
}

class RunTest : public ::testing::Test {
 protected:
  void SetUp() override { sim::installMujocoWarningHandler(); }
};

TEST_F(RunTest, SmokeSuitePassesItsCriteria) {
  const Suite suite = loadSuite(dataPath("scenarios/suites/smoke.json"));
  for (const auto& e : suite.entries) {
    const Scenario s = loadScenario(e.file, e.overrides);
    const RunResult r = runScenario(s, s.seed);
    SCOPED_TRACE(s.name);
    EXPECT_TRUE(r.ok()) << r.reason;
    for (const auto& c : r.criteria) EXPECT_TRUE(c.pass) << c.criterion.metric << " = " << c.actual;
    EXPECT_TRUE(r.pass);
    EXPECT_GT(r.trajectory.size(), 100u);
  }
  EXPECT_TRUE(sim::takeMujocoWarnings().empty());
}

TEST_F(RunTest, SameSeedSameMetricsOtherSeedDiffers) {
  const Suite suite = loadSuite(dataPath("scenarios/suites/smoke.json"));
  const Scenario s = loadScenario(suite.entries[0].file, suite.entries[0].overrides);
  const RunResult a = runScenario(s, 5), b = runScenario(s, 5), c = runScenario(s, 6);
  EXPECT_EQ(a.metrics, b.metrics);
  EXPECT_NE(a.metrics, c.metrics);
  const core::Json ja = resultJson(s, a), jb = resultJson(s, b);
  EXPECT_EQ(ja["metrics"].dump(), jb["metrics"].dump());
  EXPECT_EQ(ja["config_sha256"], jb["config_sha256"]);
  for (const char* key : {"scenario", "seed", "version", "config_sha256", "status", "reason", "sim_time_s", "wall_time_s",
                          "real_time_factor", "metrics", "criteria", "pass"}) {
    EXPECT_TRUE(ja.contains(key)) << key;
  }
}

TEST_F(RunTest, DivergingSimulationIsAFailedRunWithAReason) {
  core::Json j = standardTrack();
  // A 10 ms step with very stiff tyres: the contact solver cannot keep up.
  j["world"]["physics"] = {{"timestep_s", 0.005}};
  j["car"]["tyre"] = {{"stiffness", 1.0e7}, {"damping", 0.0}};
  j["duration_s"] = 5;
  const Scenario s = parseScenario(j, "diverge.json");
  const RunResult r = runScenario(s, 1);
  EXPECT_EQ(r.status, RunStatus::kFailed);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_FALSE(r.pass);
  sim::takeMujocoWarnings();
}

// A path-following run that drives into a wall fails, even when its criteria say nothing about
// collisions (it used to be "pass" with collisions 1); a scenario that bounds collisions itself
// decides. Goal mode keeps its own outcome.
TEST_F(RunTest, CollisionsFailAPathFollowingRunUnlessAllowed) {
  core::Json j = standardTrack();
  j["world"]["file"] = "box_room";  // its east wall's face is 3 m ahead of the start
  j["path"] = {{"segments", core::Json::array({{{"type", "line"}, {"length_m", 6.0}}})}};
  j["duration_s"] = 14;
  j["criteria"] = {{"lateral_rms_m", {{"max", 1.0}}}};
  const RunResult hit = runScenario(parseScenario(j, "wall.json"), 1);
  ASSERT_TRUE(hit.ok()) << hit.reason;
  EXPECT_GE(hit.metrics.at("collisions"), 1.0);
  EXPECT_FALSE(hit.pass);
  ASSERT_EQ(hit.criteria.size(), 2u);
  const auto& implicit = hit.criteria.back();
  EXPECT_EQ(implicit.criterion.metric, "collisions");
  EXPECT_TRUE(implicit.criterion.implicit);
  EXPECT_FALSE(implicit.pass);
  EXPECT_EQ(resultJson(parseScenario(j, "wall.json"), hit)["criteria"][1]["source"], "default");

  j["criteria"]["collisions"] = {{"max", 5}};
  const Scenario allowed = parseScenario(j, "wall.json");
  ASSERT_EQ(allowed.criteria.size(), 2u);
  for (const auto& c : allowed.criteria) EXPECT_FALSE(c.implicit);
  EXPECT_TRUE(runScenario(allowed, 1).pass);

  // Navigation scores collisions through nav_success; no default criterion is added.
  for (const char* f : {"scenarios/nav_office.json", "scenarios/barn.json"}) {
    for (const auto& c : loadScenario(dataPath(f)).criteria) EXPECT_NE(c.metric, "collisions") << f;
  }
}

TEST_F(RunTest, WritesTheThreeFiles) {
  const Suite suite = loadSuite(dataPath("scenarios/suites/smoke.json"));
  const Scenario s = loadScenario(suite.entries[1].file, suite.entries[1].overrides);
  const RunResult r = runScenario(s, 1);
  const fs::path dir = fs::temp_directory_path() / "carbench_test_run";
  fs::remove_all(dir);
  writeRunFolder(dir.string(), s, r);
  for (const char* f : {"result.json", "trajectory.csv", "config.json"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  const core::Json result = core::loadJsonFile((dir / "result.json").string());
  EXPECT_EQ(result["scenario"], "queue_drop");
  EXPECT_EQ(result["status"], "ok");
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,truth_x,truth_y,truth_yaw,est_x", 0), 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carbench::scenario

namespace carbench::scenario {
namespace {

// Counts what an observer is shown; watching must not change the run.
class CountingObserver : public RunObserver {
 public:
  void onStart(const Scenario&, const sim::Simulator&, const core::Path& path) override {
    ++starts;
    path_points = path.points.size();
  }
  void onStep(const sim::Simulator&, const StackView& view) override {
    ++steps;
    if (view.last_scan) ++steps_with_scan;
    if (view.lookahead) ++steps_with_lookahead;
  }
  void onMessage(double t, const core::SensorMessage& m) override {
    ++messages;
    if (std::holds_alternative<core::LaserScan>(m)) ++scans;
    stamps_ok = stamps_ok && std::visit([&](const auto& msg) { return msg.stamp <= t + 1e-9; }, m);
  }
  void onEstimate(double, const core::Odometry&) override { ++estimates; }
  void onCommand(const core::Twist&) override { ++commands; }
  void onFinish(const RunResult& r) override { finished_metrics = r.metrics.size(); }

  int starts = 0, steps = 0, steps_with_scan = 0, steps_with_lookahead = 0, messages = 0, scans = 0;
  int estimates = 0, commands = 0;
  std::size_t path_points = 0, finished_metrics = 0;
  bool stamps_ok = true;
};

TEST_F(RunTest, ObserversSeeTheRunWithoutChangingIt) {
  const Suite suite = loadSuite(dataPath("scenarios/suites/smoke.json"));
  Scenario s = loadScenario(suite.entries[0].file, suite.entries[0].overrides);
  const RunResult plain = runScenario(s, 3);
  CountingObserver a, b;
  const RunResult watched = runScenario(s, 3, RunOptions{{}, {&a, &b}});
  EXPECT_EQ(plain.metrics, watched.metrics);
  EXPECT_EQ(plain.trajectory.size(), watched.trajectory.size());
  EXPECT_EQ(a.starts, 1);
  EXPECT_GT(a.path_points, 10u);
  // One call per physics step (1 kHz) over the simulated time.
  EXPECT_NEAR(a.steps, watched.sim_time_s * 1000.0, 2.0);
  EXPECT_GT(a.messages, a.steps / 10);
  EXPECT_GT(a.scans, 0);
  EXPECT_GT(a.steps_with_scan, 0);
  EXPECT_GT(a.steps_with_lookahead, 0);  // pure pursuit reports its lookahead point
  EXPECT_GT(a.estimates, 0);
  EXPECT_GT(a.commands, 0);
  EXPECT_TRUE(a.stamps_ok) << "a message was delivered before it was measured";
  EXPECT_EQ(a.finished_metrics, watched.metrics.size());
  EXPECT_EQ(a.messages, b.messages);
  EXPECT_EQ(a.steps, b.steps);
}

}  // namespace
}  // namespace carbench::scenario

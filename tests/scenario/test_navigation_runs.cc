// Goal mode end to end: outcome codes and nav metrics of short runs, and bad goal input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "core/map_io.h"
#include "sim/mujoco_util.h"
#include "sim/simulator.h"
#include "sim/world_map.h"
#include "support/config_error.h"

namespace carbench::scenario {
namespace {

namespace fs = std::filesystem;

core::Json officeGoal() {
  return core::loadJsonFile((fs::path(CARBENCH_TEST_DATA_DIR) / "scenarios" / "nav_office.json").string());
}

std::string errorOf(const core::Json& j) {
  return test_support::errorOf([&] { parseScenario(j, "nav.json"); });
}

class NavRunTest : public ::testing::Test {
 protected:
  void SetUp() override { sim::installMujocoWarningHandler(); }
};

TEST_F(NavRunTest, ReachableGoalSucceeds) {
  core::Json j = officeGoal();
  j["goal"] = {{"x", 4.0}, {"y", 0.0}, {"yaw", 0.0}};  // along the corridor
  const Scenario s = parseScenario(j, "nav.json");
  const RunResult r = runScenario(s, 1);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "success") << r.outcome_reason;
  EXPECT_EQ(r.metrics.at("nav_success"), 1.0);
  EXPECT_EQ(r.metrics.at("nav_collision") + r.metrics.at("nav_timeout") + r.metrics.at("nav_stuck") + r.metrics.at("nav_no_path"), 0.0);
  EXPECT_GT(r.metrics.at("nav_time_s"), 4.0 / 0.5 - 0.5);  // at most 0.5 m/s
  EXPECT_LT(r.metrics.at("nav_time_s"), 20.0);
  EXPECT_NEAR(r.metrics.at("path_length_m"), 4.0, 0.4);
  EXPECT_GT(r.metrics.at("min_clearance_m"), 0.1);
  EXPECT_GT(r.metrics.at("nav_score_2ot"), 0.0);
  EXPECT_GT(r.metrics.at("nav_score_2ot"), r.metrics.at("nav_score_4ot"));
  EXPECT_LT(r.sim_time_s, 20.0);  // the run ends at success
  EXPECT_TRUE(sim::takeMujocoWarnings().empty());
}

// Without a static map the navigator sees only the lidar (as BARN's move_base does): it still
// gets round the office's walls it only discovers on the way, and the scorer still judges
// clearance on the ground truth.
TEST_F(NavRunTest, WithoutAStaticMapTheLidarBuildsTheMap) {
  core::Json j = officeGoal();
  j["goal"] = {{"x", 4.0}, {"y", 0.0}, {"yaw", 0.0}};
  j["planner"]["use_static_map"] = false;
  j["planner"]["costmap"]["scan_memory"] = true;
  const RunResult r = runScenario(parseScenario(j, "nav.json"), 1);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "success") << r.outcome_reason;
  EXPECT_GT(r.metrics.at("min_clearance_m"), 0.05);
  EXPECT_LT(r.metrics.at("min_clearance_m"), 2.0);
}

// The static map from a map_server file (here the world's exported ground truth) plans the
// same way; a missing file is bad input naming the key.
TEST_F(NavRunTest, StaticMapFromAMapFile) {
  const std::string base = (fs::temp_directory_path() / ("carbench_test_nav_map_" + std::to_string(::getpid()))).string();
  core::Json j = officeGoal();
  j["goal"] = {{"x", 4.0}, {"y", 0.0}, {"yaw", 0.0}};
  {
    const Scenario s = parseScenario(j, "nav.json");
    sim::Simulator sim(s.sim, 1);
    core::writeMapYaml(sim::worldOccupancyGrid(sim.model(), {.resolution_m = s.planner["costmap"]["resolution_m"].get<double>()}), base);
  }
  j["planner"]["map_file"] = base + ".yaml";
  const RunResult r = runScenario(parseScenario(j, "nav.json"), 1);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "success") << r.outcome_reason;
  EXPECT_GT(r.metrics.at("min_clearance_m"), 0.1);
  fs::remove(base + ".yaml");
  fs::remove(base + ".pgm");
  j["planner"]["map_file"] = "/nonexistent/map.yaml";
  const std::string e = test_support::errorOf([&] { runScenario(parseScenario(j, "nav.json"), 1); });
  EXPECT_NE(e.find("planner.map_file"), std::string::npos) << e;
}

// BARN's outcomes are success, collision and timeout: a navigator without a path leaves the car
// standing until the limit, so the run ends at once as a timeout flagged nav_no_path.
TEST_F(NavRunTest, UnreachableGoalIsATimeoutFlaggedNoPathAtOnce) {
  core::Json j = officeGoal();
  j["goal"] = {{"x", 2.0}, {"y", 0.85}, {"yaw", 0.0}};  // inside the corridor's north wall
  const RunResult r = runScenario(parseScenario(j, "nav.json"), 1);
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "timeout") << r.outcome_reason;
  EXPECT_NE(r.outcome_reason.find("inside an obstacle"), std::string::npos) << r.outcome_reason;
  EXPECT_EQ(r.metrics.at("nav_no_path"), 1.0);
  EXPECT_EQ(r.metrics.at("nav_timeout"), 1.0);
  EXPECT_EQ(r.metrics.at("nav_stuck"), 0.0);
  EXPECT_LT(r.sim_time_s, 2.0);
  EXPECT_FALSE(r.pass);
  j["goal"] = {{"x", 14.0}, {"y", 0.0}};  // outside the office: walled off
  EXPECT_EQ(runScenario(parseScenario(j, "nav.json"), 1).metrics.at("nav_no_path"), 1.0);
  j["goal"] = {{"x", 9000.0}, {"y", 0.0}};  // far outside the map
  const RunResult far = runScenario(parseScenario(j, "nav.json"), 1);
  EXPECT_STREQ(planning::navOutcomeName(far.outcome), "timeout");
  EXPECT_EQ(far.metrics.at("nav_no_path"), 1.0);
  EXPECT_NE(far.outcome_reason.find("outside the map"), std::string::npos) << far.outcome_reason;
}

// BARN's run.py starts the clock when the robot has moved 0.1 m from its start, and times out
// 100 s after that; planner.clock_start_m and planner.time_limit_s are those two rules.
TEST_F(NavRunTest, TheClockStartsAfterTheFirstTenthOfAMetreAndTheLimitCountsFromThere) {
  core::Json j = officeGoal();
  j["goal"] = {{"x", 4.0}, {"y", 0.0}, {"yaw", 0.0}};
  j["planner"]["clock_start_m"] = 0.0;
  const RunResult at_delay = runScenario(parseScenario(j, "nav.json"), 1);
  j["planner"]["clock_start_m"] = 0.1;
  const RunResult at_motion = runScenario(parseScenario(j, "nav.json"), 1);
  ASSERT_EQ(at_delay.metrics.at("nav_success"), 1.0) << at_delay.outcome_reason;
  ASSERT_EQ(at_motion.metrics.at("nav_success"), 1.0) << at_motion.outcome_reason;
  // Same run, same end; the clock started later, by at least 0.1 m at the top speed of 0.5 m/s.
  EXPECT_EQ(at_delay.sim_time_s, at_motion.sim_time_s);
  EXPECT_GT(at_delay.metrics.at("nav_time_s") - at_motion.metrics.at("nav_time_s"), 0.1 / 0.5);
  EXPECT_LT(at_delay.metrics.at("nav_time_s") - at_motion.metrics.at("nav_time_s"), 2.0);
  // A 3 s limit ends the run 3 s after the clock's start, a timeout of exactly 3 s.
  j["planner"]["time_limit_s"] = 3.0;
  const RunResult limited = runScenario(parseScenario(j, "nav.json"), 1);
  EXPECT_STREQ(planning::navOutcomeName(limited.outcome), "timeout") << limited.outcome_reason;
  EXPECT_NEAR(limited.metrics.at("nav_time_s"), 3.0, 0.011);  // scored at the sample rate
  EXPECT_GT(limited.sim_time_s, 1.0 + 3.0);  // the start delay, then some motion, then 3 s
  EXPECT_EQ(limited.metrics.at("nav_stuck") + limited.metrics.at("nav_no_path"), 0.0);
}

TEST_F(NavRunTest, TooShortARunTimesOut) {
  core::Json j = officeGoal();
  j["duration_s"] = 4.0;
  const RunResult r = runScenario(parseScenario(j, "nav.json"), 1);
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "timeout") << r.outcome_reason;
  EXPECT_EQ(r.metrics.at("nav_timeout"), 1.0);
  EXPECT_EQ(r.metrics.at("nav_score_2ot"), 0.0);
  EXPECT_EQ(r.metrics.at("nav_score_4ot"), 0.0);
}

TEST_F(NavRunTest, FootprintWiderThanEveryDoorHasNoPath) {
  core::Json j = officeGoal();  // the lounge is behind a 0.9 m door
  j["planner"]["footprint"] = {{"length_m", 1.2}, {"width_m", 1.0}};
  const RunResult r = runScenario(parseScenario(j, "nav.json"), 1);
  EXPECT_EQ(r.metrics.at("nav_no_path"), 1.0) << r.outcome_reason;
  EXPECT_STREQ(planning::navOutcomeName(r.outcome), "timeout") << r.outcome_reason;
}

TEST(NavScenario, BadGoalsNameTheKey) {
  core::Json j = officeGoal();
  j["path"] = {{"waypoints", core::Json::array()}};
  EXPECT_NE(errorOf(j).find("either path or goal"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["goal"] = {{"x", 1.0}};
  EXPECT_NE(errorOf(j).find("goal needs x and y"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["goal"] = {{"x", 1.0}, {"y", "north"}};
  EXPECT_NE(errorOf(j).find("goal.y"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["goal"] = {{"x", 1.0}, {"y", 2.0}, {"z", 0}};
  EXPECT_NE(errorOf(j).find("goal.z"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["planner"]["dwa"]["max_v_mps"] = -1;
  EXPECT_NE(errorOf(j).find("planner.dwa.max_v_mps"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["planner"] = {{"type", "path_follow"}};
  EXPECT_NE(errorOf(j).find("planner.type \"navigation\""), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["planner"]["use_static_map"] = false;
  EXPECT_EQ(errorOf(j), "nav.json: planner.costmap.scan_memory must be true when use_static_map is false (obstacles out of the lidar's view would be forgotten)");
  j["planner"]["costmap"]["scan_memory"] = true;
  j["planner"]["costmap"]["use_scan"] = false;
  EXPECT_NE(errorOf(j).find("planner.costmap.use_scan must be true"), std::string::npos) << errorOf(j);
  j = officeGoal();
  j["planner"]["type"] = "path_follow";
  j.erase("goal");
  j["path"] = {{"type", "segments"}};
  j["planner"] = {{"type", "path_follow"}, {"use_static_map", false}};
  EXPECT_NE(errorOf(j).find("planner.use_static_map"), std::string::npos) << "path_follow has no parameters: " << errorOf(j);
  // goal "world" on a world that defines none: an error naming the world, not a failed run.
  j = officeGoal();
  j["goal"] = "world";
  const Scenario s = parseScenario(j, "nav.json");
  EXPECT_THROW(runScenario(s, 1), core::ConfigError);
}

}  // namespace
}  // namespace carbench::scenario

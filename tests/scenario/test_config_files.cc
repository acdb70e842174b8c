// Suites, goals and criteria are read by the same Params reader as the rest of a scenario: the
// same errors (file, full key, allowed values) and the same unknown-key rule.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/params.h"
#include "scenario/scenario.h"
#include "support/config_error.h"

namespace carbench::scenario {
namespace {

namespace fs = std::filesystem;
using core::Json;
using test_support::errorOf;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

// Writes `j` as a suite file in a scratch folder and returns its path.
std::string writeSuite(const Json& j, const std::string& name = "suite.json") {
  const fs::path dir = fs::temp_directory_path() / ("carbench_config_files_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << j.dump(2);
  return p.string();
}

std::string suiteError(const Json& j) {
  const std::string file = writeSuite(j);
  return errorOf([&] { loadSuite(file); });
}

Json officeGoal() { return core::loadJsonFile(dataPath("scenarios/nav_office.json")); }

std::string scenarioError(const Json& j) {
  return errorOf([&] { parseScenario(j, "nav.json"); });
}

bool hasKey(const std::vector<core::ParamDoc>& rows, const std::string& key) {
  return std::any_of(rows.begin(), rows.end(), [&](const core::ParamDoc& r) { return r.key == key; });
}

TEST(SuiteFiles, ReadEntriesAsNamesOrObjects) {
  const Suite s = loadSuite(dataPath("scenarios/suites/league.json"));
  EXPECT_EQ(s.name, "league");
  ASSERT_EQ(s.entries.size(), 10u);
  EXPECT_TRUE(s.entries[0].overrides.empty());
  EXPECT_EQ(s.entries[1].overrides,
            (std::vector<std::string>{"name=\"standard_track_fast\"", "path.target_speed_mps=0.8"}));
  EXPECT_TRUE(s.isLeague());
  const Json unnamed{{"scenarios", {dataPath("scenarios/standard_track.json")}}};
  EXPECT_EQ(loadSuite(writeSuite(unnamed, "my_suite.json")).name, "my_suite") << "the file name when absent";
}

TEST(SuiteFiles, BadSuitesNameTheFileAndTheKey) {
  const std::string track = dataPath("scenarios/standard_track.json");
  std::string e = suiteError({{"name", 3}, {"scenarios", {track}}});
  EXPECT_NE(e.find("suite.json: name must be a string, got number 3"), std::string::npos) << e;
  e = suiteError({{"name", "x"}});
  EXPECT_NE(e.find("suite.json: scenarios is required"), std::string::npos) << e;
  e = suiteError({{"scenarios", Json::array()}});
  EXPECT_NE(e.find("suite.json: scenarios must not be empty"), std::string::npos) << e;
  e = suiteError({{"scenarios", {track, {{"file", track}, {"sett", Json::object()}}}}});
  EXPECT_NE(e.find("unknown key scenarios[1].sett"), std::string::npos) << e;
  e = suiteError({{"scenarios", {{{"set", {{"duration_s", 5}}}}}}});
  EXPECT_NE(e.find("scenarios[0].file is required"), std::string::npos) << e;
  e = suiteError({{"scenarios", {3}}});
  EXPECT_NE(e.find("scenarios[0] must be a string or an object {file, set}, got number 3"), std::string::npos) << e;
  e = suiteError({{"scenarios", {"nowhere.json"}}});
  EXPECT_NE(e.find("scenarios[0].file"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  e = suiteError({{"scenarios", {track}}, {"colour", "red"}});
  EXPECT_NE(e.find("unknown key colour"), std::string::npos) << e;
}

TEST(Goals, StringOtherThanWorldOrMalformedPoseIsAnError) {
  Json j = officeGoal();
  j["goal"] = "north";
  EXPECT_NE(scenarioError(j).find("nav.json: goal = \"north\" is not one of: world"), std::string::npos) << scenarioError(j);
  j["goal"] = 3;
  EXPECT_NE(scenarioError(j).find("nav.json: goal must be a string or an object {x, y, yaw}"), std::string::npos)
      << scenarioError(j);
  j["goal"] = {{"x", 1.0}};
  EXPECT_NE(scenarioError(j).find("nav.json: goal.y is required"), std::string::npos) << scenarioError(j);
  j["goal"] = {{"x", 1.0}, {"y", 2e4}};
  EXPECT_NE(scenarioError(j).find("goal.y = 20000 is out of range [-10000, 10000] m"), std::string::npos)
      << scenarioError(j);
}

TEST(Goals, PoseAndWorldAreRead) {
  Json j = officeGoal();
  j["goal"] = {{"x", 1.5}, {"y", -2}};
  const Scenario s = parseScenario(j, "nav.json");
  ASSERT_TRUE(s.goal.has_value());
  EXPECT_FALSE(s.goal->from_world);
  EXPECT_EQ(s.goal->pose.x, 1.5);
  EXPECT_EQ(s.goal->pose.y, -2.0);
  EXPECT_EQ(s.goal->pose.yaw, 0.0);
  EXPECT_EQ(s.resolved["goal"], j["goal"]) << "config.json keeps the goal as written";
  const Scenario corridor = loadScenario(dataPath("scenarios/nav_corridor.json"));
  ASSERT_TRUE(corridor.goal.has_value());
  EXPECT_TRUE(corridor.goal->from_world);
}

TEST(Criteria, BoundsAreReadInOrderAndCheckedByKey) {
  Json j = core::loadJsonFile(dataPath("scenarios/standard_track.json"));
  j["criteria"] = {{"lateral_rms_m", {{"min", 0}, {"max", 1}}}, {"cmd_jitter_std_rad_s", {{"max", 0.5}}}};
  const Scenario s = parseScenario(j, "track.json");
  ASSERT_EQ(s.criteria.size(), 4u);  // and the implicit collisions <= 0 of a path-following run
  EXPECT_EQ(s.criteria[0].metric, "cmd_jitter_std_rad_s");
  EXPECT_EQ(s.criteria[1].op, "max");
  EXPECT_EQ(s.criteria[2].op, "min");
  EXPECT_EQ(s.criteria[3].metric, "collisions");
  EXPECT_TRUE(s.criteria[3].implicit);
  EXPECT_EQ(s.resolved["criteria"].dump(), j["criteria"].dump()) << "config.json keeps the criteria as written";
  auto error = [&](const Json& criteria) {
    j["criteria"] = criteria;
    return errorOf([&] { parseScenario(j, "track.json"); });
  };
  EXPECT_NE(error({{"lateral_rms_m", Json::object()}}).find("criteria.lateral_rms_m.max or min is required"), std::string::npos);
  EXPECT_NE(error({{"lateral_rms_m", {{"max", "small"}}}}).find("criteria.lateral_rms_m.max must be a number"), std::string::npos);
  EXPECT_NE(error({{"lateral_rms_m", {{"below", 1}}}}).find("unknown key criteria.lateral_rms_m.below"), std::string::npos);
  EXPECT_NE(error(Json::array()).find("criteria must be an object"), std::string::npos);
}

TEST(ConfigDocs, SuiteGoalAndCriteriaKeysAreDocumented) {
  const auto scenario_rows = describeScenarioKeys();
  for (const char* key : {"goal", "goal.x", "goal.y", "goal.yaw", "criteria", "criteria.<metric>.max", "criteria.<metric>.min"}) {
    EXPECT_TRUE(hasKey(scenario_rows, key)) << key;
  }
  const auto suite_rows = describeSuiteKeys();
  for (const char* key : {"name", "description", "scenarios", "scenarios[].file", "scenarios[].set", "grid", "seeds"}) {
    EXPECT_TRUE(hasKey(suite_rows, key)) << key;
  }
  for (const auto& row : suite_rows) EXPECT_FALSE(row.doc.empty()) << row.key;
  std::ifstream in(dataPath("docs/parameters.md"));
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(doc.find("## Suite files\n\n" + core::formatParamTable(suite_rows)), std::string::npos)
      << "docs/parameters.md is stale: regenerate it with `carbench params`";
}

}  // namespace
}  // namespace carbench::scenario

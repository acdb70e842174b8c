// Sweep files are read by the same Params reader as scenarios: errors name the file and the full
// key, unknown keys are errors, and cross-field checks (base or suite, axes not also in "set")
// run when the file is loaded.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "batch/sweep.h"
#include "support/config_error.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;
using core::Json;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

std::string writeSweep(const Json& j, const std::string& name = "config.json") {
  const fs::path dir = fs::temp_directory_path() / ("carbench_sweep_config_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << j.dump(2);
  return (dir / name).string();
}

Json sweepOf(const Json& grid) {
  return Json{{"base", dataPath("scenarios/standard_track.json")}, {"grid", grid}};
}

std::string sweepError(const Json& j) {
  const std::string file = writeSweep(j);
  return test_support::errorOf([&] { loadSweep(file); });
}

#define EXPECT_ERROR(json, needle)                                                                 \
  do {                                                                                           \
    const std::string e = sweepError(json);                                                      \
    EXPECT_NE(e.find(needle), std::string::npos) << "expected '" << (needle) << "' in: " << e;   \
    EXPECT_NE(e.find("config.json"), std::string::npos) << e;                                    \
  } while (false)

TEST(SweepConfig, GridThatIsNotAnObjectNamesTheKey) {
  EXPECT_ERROR(sweepOf(Json::array({0.1, 0.2})), "config.json: grid must be an object {key: ...}, got array");
  EXPECT_ERROR(sweepOf(3), "grid must be an object");
  EXPECT_ERROR(sweepOf({{"car.motor.tau_s", 0.1}}), "grid.car.motor.tau_s must be a list or an object {from, to, steps}");
  EXPECT_ERROR(sweepOf({{"car.motor.tau_s", {{"from", 0.1}, {"to", "x"}, {"steps", 2}}}}), "grid.car.motor.tau_s.to must be a number");
  EXPECT_ERROR(sweepOf({{"car.motor.tau_s", {{"from", 0.1}, {"to", 0.2}, {"steps", 2}, {"step", 1}}}}),
               "unknown key grid.car.motor.tau_s.step");
  EXPECT_ERROR(sweepOf({{"car..tau_s", {0.1}}}), "grid: \"car..tau_s\" is not a scenario key");
}

TEST(SweepConfig, TopLevelKeysAreCheckedByType) {
  Json j = sweepOf({{"car.motor.tau_s", {0.1}}});
  j["name"] = 3;
  EXPECT_ERROR(j, "config.json: name must be a string, got number 3");
  j["name"] = "two words";
  EXPECT_ERROR(j, "name = \"two words\"");
  j = sweepOf({{"car.motor.tau_s", {0.1}}});
  j["set"] = Json::array();
  EXPECT_ERROR(j, "set must be an object");
  j = sweepOf({{"car.motor.tau_s", {0.1}}});
  j.erase("base");
  EXPECT_ERROR(j, "exactly one of \"base\"");
  j = sweepOf({{"car.motor.tau_s", {0.1}}});
  j["seeds"] = {{"from", 3}, {"to", 1}};
  EXPECT_ERROR(j, "seeds.to = 1 is out of range [3, 100002]");
  j["seeds"] = {{"from", 3}};
  EXPECT_ERROR(j, "seeds.to is required");
  j["seeds"] = "many";
  EXPECT_ERROR(j, "seeds must be a list or an object {from, to}");
}

TEST(SweepConfig, RandomPartIsCheckedAtLoadTime) {
  Json j{{"base", dataPath("scenarios/standard_track.json")}};
  j["random"] = {{"axes", {{"car.motor.tau_s", {{"uniform", {0.05, 0.1}}}}}}};
  EXPECT_ERROR(j, "random.draws is required");
  j["random"]["draws"] = 0;
  EXPECT_ERROR(j, "random.draws = 0 is out of range [1, 1000000]");
  j["random"] = {{"draws", 2}};
  EXPECT_ERROR(j, "random.axes must not be empty");
  j["random"] = {{"draws", 2}, {"axes", {{"car.motor.tau_s", {{"uniform", {0.05, 0.1}}, {"normal", {0, 1}}}}}}};
  EXPECT_ERROR(j, "random.axes.car.motor.tau_s.uniform, log_uniform, normal or choice: give exactly one");
  j["random"] = {{"draws", 2}, {"axes", {{"car.motor.tau_s", {{"log_uniform", {0, 0.1}}}}}}};
  EXPECT_ERROR(j, "random.axes.car.motor.tau_s.log_uniform needs 0 < lo");
  j["random"] = {{"draws", 2}, {"axes", {{"car.motor.tau_s", {{"normal", {0.1}}}}}}};
  EXPECT_ERROR(j, "random.axes.car.motor.tau_s.normal must be two finite numbers");
  j["set"] = {{"car.motor.tau_s", 0.1}};
  j["random"] = {{"draws", 2}, {"axes", {{"car.motor.tau_s", {{"normal", {0.1, 0.01}}}}}}};
  EXPECT_ERROR(j, "random.axes.car.motor.tau_s is also in \"set\"");
}

TEST(SweepConfig, NameDefaultsToTheFileName) {
  const Sweep s = loadSweep(writeSweep(sweepOf({{"car.motor.tau_s", {0.1, 0.2}}}), "my_sweep.json"));
  EXPECT_EQ(s.name, "my_sweep");
  EXPECT_EQ(s.cases.size(), 2u);
}

TEST(SweepConfig, EveryKeyIsDocumented) {
  const auto rows = describeSweepKeys();
  for (const char* key : {"name", "base", "suite", "set", "grid", "grid.<key>.from", "grid.<key>.steps", "seeds",
                          "seeds.from", "random", "random.seed", "random.draws", "random.axes.<key>.uniform",
                          "random.axes.<key>.choice"}) {
    EXPECT_TRUE(std::any_of(rows.begin(), rows.end(), [&](const core::ParamDoc& r) { return r.key == key; })) << key;
  }
  for (const auto& row : rows) {
    EXPECT_FALSE(row.doc.empty()) << row.key;
    EXPECT_FALSE(row.default_value.empty()) << row.key;
  }
  std::ifstream in(dataPath("docs/parameters.md"));
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(doc.find("## Sweep files\n\n" + core::formatParamTable(rows)), std::string::npos)
      << "docs/parameters.md is stale: regenerate it with `carbench params`";
}

TEST(SweepConfig, LeaguesShareTheGridAndSeedsReader) {
  const Sweep league = loadSweep(dataPath("scenarios/suites/league.json"));
  EXPECT_EQ(league.base_kind, "suite");
  EXPECT_EQ(league.cases.size(), 300u);
  const std::string file = writeSweep(Json{{"scenarios", {dataPath("scenarios/standard_track.json")}}, {"grid", {{"x", 1}}}});
  EXPECT_NE(test_support::errorOf([&] { loadSweep(file); }).find("grid.x must be a list or an object"), std::string::npos);
}

}  // namespace
}  // namespace carbench::batch

// `carbench baseline update`: refuses to overwrite without --force, records a suite folder plus
// baseline.json, drops trajectories, never leaves half a baseline; the gate checks baseline.json.
#include <gtest/gtest.h>

#include "support/config_error.h"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "batch/baseline.h"
#include "batch/gate.h"
#include "core/error.h"
#include "scenario/metrics.h"
#include "scenario/results.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;
using core::Json;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("carbench_baseline_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using test_support::errorOf;

// A suite folder as `carbench run SUITE` writes it, from hand-made results.
void writeHandSuite(const fs::path& dir, const std::vector<std::string>& ids) {
  for (const auto& id : ids) {
    scenario::Scenario s;
    s.name = id;
    s.resolved = {{"name", id}};
    scenario::RunResult r;
    r.scenario = id;
    r.seed = 3;
    for (const auto& m : scenario::metricNames()) r.metrics[m] = 0.0;
    r.metrics["lateral_rms_m"] = 0.01;
    r.metrics["completed"] = 1.0;
    r.pass = true;
    scenario::writeRunFolder((dir / id).string(), s, r);
  }
  scenario::writeSuiteFile(dir.string(), "hand", ids);
}

TEST(Baseline, RefusesToOverwriteWithoutForce) {
  const auto d = freshDir("overwrite");
  const auto target = d / "smoke";
  EXPECT_NO_THROW(checkBaselineTarget(target.string(), false)) << "a new folder is fine";
  fs::create_directories(target);
  EXPECT_NO_THROW(checkBaselineTarget(target.string(), true)) << "an empty folder may be replaced with --force";
  std::ofstream(target / "baseline.json") << "{}";
  const std::string e = errorOf([&] { checkBaselineTarget(target.string(), false); });
  EXPECT_NE(e.find(target.string()), std::string::npos) << e;
  EXPECT_NE(e.find("--force"), std::string::npos) << e;
  EXPECT_NO_THROW(checkBaselineTarget(target.string(), true));
  // Something that is not a baseline is never deleted, even with --force.
  const auto other = d / "notes";
  fs::create_directories(other);
  std::ofstream(other / "todo.txt") << "keep me";
  EXPECT_NE(errorOf([&] { checkBaselineTarget(other.string(), true); }).find("not a baseline folder"), std::string::npos);
  // updateBaseline checks before it runs anything (the suite file does not even exist).
  BaselineOptions o;
  o.suite_file = (d / "no_such_suite.json").string();
  o.out = target.string();
  EXPECT_NE(errorOf([&] { updateBaseline(o); }).find("--force"), std::string::npos);
  EXPECT_TRUE(fs::exists(target / "baseline.json")) << "the old baseline is untouched";
}

TEST(Baseline, RecordDropsTrajectoriesAndWritesBaselineJson) {
  const auto d = freshDir("record");
  writeHandSuite(d, {"alpha", "beta"});
  ASSERT_TRUE(fs::exists(d / "alpha" / "trajectory.csv"));
  BaselineOptions o;
  o.suite_file = "scenarios/suites/hand.json";
  o.overrides = {"duration_s=5"};
  const Json j = recordBaseline(d.string(), o);
  for (const char* id : {"alpha", "beta"}) {
    EXPECT_FALSE(fs::exists(d / id / "trajectory.csv")) << id;
    EXPECT_TRUE(fs::exists(d / id / "result.json")) << id;
    EXPECT_TRUE(fs::exists(d / id / "config.json")) << id;
  }
  const Json file = core::loadJsonFile((d / "baseline.json").string());
  EXPECT_EQ(file, j);
  EXPECT_EQ(file["suite"], "hand");
  EXPECT_EQ(file["version"], scenario::version());
  EXPECT_EQ(file["created_from"], "scenarios/suites/hand.json");
  EXPECT_EQ(file["overrides"], Json::array({"duration_s=5"}));
  ASSERT_TRUE(file["cases"].contains("alpha"));
  const Json alpha = core::loadJsonFile((d / "alpha" / "result.json").string());
  EXPECT_EQ(file["cases"]["alpha"]["config_sha256"], alpha["config_sha256"]);
  EXPECT_EQ(file["cases"]["alpha"]["version"], alpha["version"]);
  // The baseline is still a suite folder the gate reads, and gates itself clean.
  const auto r = gateFolders(d.string(), d.string(), defaultGateConfig());
  EXPECT_TRUE(r.pass());
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Baseline, GateChecksBaselineJson) {
  const auto base = freshDir("meta_base"), cur = freshDir("meta_cur");
  writeHandSuite(base, {"alpha"});
  writeHandSuite(cur, {"alpha"});
  std::ofstream(base / "baseline.json") << R"({"suite": "other", "cases": {}})";
  EXPECT_NE(errorOf([&] { gateFolders(cur.string(), base.string(), defaultGateConfig()); }).find("baseline.json: suite"),
            std::string::npos);
  std::ofstream(base / "baseline.json") << R"({"suite": "hand", "cases": {"gamma": {}}})";
  EXPECT_NE(errorOf([&] { gateFolders(cur.string(), base.string(), defaultGateConfig()); }).find("cases.gamma"),
            std::string::npos);
  std::ofstream(base / "baseline.json") << R"({"suite": )";
  EXPECT_NE(errorOf([&] { gateFolders(cur.string(), base.string(), defaultGateConfig()); }).find("baseline.json"),
            std::string::npos);
}

// A real (tiny) suite: two seconds of driving on a short line.
std::string writeTinySuite(const fs::path& dir, bool impossible) {
  Json entry = {{"file", (fs::path(CARBENCH_TEST_DATA_DIR) / "scenarios" / "standard_track.json").string()},
                {"set", {{"path.segments", Json::array({{{"type", "line"}, {"length_m", 0.3}}})}, {"duration_s", 3}}}};
  if (impossible) entry["set"]["criteria.lateral_rms_m.max"] = 1e-9;
  const Json suite = {{"name", "tiny"}, {"description", "test"}, {"scenarios", Json::array({entry})}};
  const fs::path f = dir / (impossible ? "tiny_impossible.json" : "tiny.json");
  std::ofstream(f) << suite.dump(2);
  return f.string();
}

TEST(Baseline, UpdateRunsTheSuiteAndReplacesOnlyWithForce) {
  const auto d = freshDir("update");
  BaselineOptions o;
  o.out = (d / "baselines" / "tiny").string();
  o.suite_file = writeTinySuite(d, true);
  std::vector<std::string> log;
  auto s = updateBaseline(o, [&](const std::string& line) { log.push_back(line); });
  EXPECT_FALSE(s.written) << "a suite whose criteria fail is not recorded without allow_failing";
  EXPECT_EQ(s.failed, 1u);
  EXPECT_FALSE(fs::exists(o.out));
  EXPECT_FALSE(fs::exists(o.out + ".partial"));
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("standard_track: FAIL"), std::string::npos);

  o.allow_failing = true;
  s = updateBaseline(o);
  EXPECT_TRUE(s.written);
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "baseline.json"));
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "suite.json"));
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "standard_track" / "config.json"));
  EXPECT_FALSE(fs::exists(fs::path(o.out) / "standard_track" / "trajectory.csv"));

  o.allow_failing = false;
  o.suite_file = writeTinySuite(d, false);
  EXPECT_NE(errorOf([&] { updateBaseline(o); }).find("--force"), std::string::npos);
  o.force = true;
  o.keep_trajectories = true;
  s = updateBaseline(o);
  ASSERT_TRUE(s.written);
  EXPECT_EQ(s.failed, 0u);
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "standard_track" / "trajectory.csv"));
  const Json meta = core::loadJsonFile((fs::path(o.out) / "baseline.json").string());
  EXPECT_EQ(meta["suite"], "tiny");
  EXPECT_TRUE(meta["cases"]["standard_track"]["pass"].get<bool>());

  // A second run of the same suite gates clean against it (a run is a pure function of
  // scenario, seed and version).
  const auto cur = d / "current";
  BaselineOptions again = o;
  again.out = cur.string();
  ASSERT_TRUE(updateBaseline(again).written);
  const auto r = gateFolders(cur.string(), o.out, defaultGateConfig());
  EXPECT_TRUE(r.pass()) << gateTable(r, true);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.count(Verdict::kImproved), 0u);
}

}  // namespace
}  // namespace carbench::batch

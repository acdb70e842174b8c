// Regression gating: tolerances, directions, missing cases, criteria, warnings, gate files, and
// the JUnit / Markdown / gate.json outputs. Folders are built by hand in a temporary folder.
#include <gtest/gtest.h>

#include "support/config_error.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

#include "batch/gate.h"
#include "batch/junit.h"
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
  const fs::path d = fs::temp_directory_path() / ("carbench_gate_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One hand-made case: a scenario's metrics, pass flag and configuration, written with the
// runner's own writeRunFolder so the files are exactly what `carbench run` writes.
struct Case {
  explicit Case(std::string case_id) : id(std::move(case_id)) {
    metrics = {{"lateral_rms_m", 0.01},       {"lateral_max_m", 0.03},        {"lateral_rms_est_m", 0.012},
               {"yaw_rms_rad", 0.02},         {"yaw_max_rad", 0.06},          {"cmd_jitter_std_rad_s", 0.08},
               {"cmd_jitter_excess_rad_s", 0.05}, {"cmd_rate_rms_rad_s2", 1.0}, {"est_position_rms_m", 0.01},
               {"est_yaw_rms_rad", 0.01},     {"completed", 1.0},             {"duration_s", 10.0},
               {"collisions", 0.0},           {"saturation_fraction", 0.0},   {"progress_m", 1.5},
               {"est_yaw_final_rad", 0.01},   {"cmd_dropped_fraction", 0.4},  {"cmd_age_mean_s", 0.05}};
    config = {{"name", id}, {"duration_s", 10}};
  }
  std::string id;
  scenario::MetricMap metrics;
  bool pass = true;
  std::string status = "ok";
  std::string reason;
  double criterion_actual = 0.01;
  double wall_time_s = 0.5;
  Json config;

  scenario::Scenario scenarioObject() const {
    scenario::Scenario s;
    s.name = id;
    s.resolved = config;
    return s;
  }
  scenario::RunResult runResult() const {
    scenario::RunResult r;
    r.scenario = id;
    r.seed = 1;
    r.status = status == "ok" ? scenario::RunStatus::kOk : scenario::RunStatus::kFailed;
    r.reason = reason;
    r.sim_time_s = 10.0;
    r.wall_time_s = wall_time_s;
    r.metrics = metrics;
    r.criteria.push_back({scenario::Criterion{"lateral_rms_m", "max", 0.03}, criterion_actual, pass});
    r.pass = pass;
    return r;
  }
  Json resultJson() const { return scenario::resultJson(scenarioObject(), runResult()); }
};

void writeSuite(const fs::path& dir, const std::string& suite, const std::vector<Case>& cases) {
  std::vector<std::string> names;
  for (const auto& c : cases) {
    fs::remove_all(dir / c.id);
    scenario::writeRunFolder((dir / c.id).string(), c.scenarioObject(), c.runResult());
    names.push_back(c.id);
  }
  scenario::writeSuiteFile(dir.string(), suite, names);
}

std::size_t gatedMetricCount() {
  const GateConfig c = defaultGateConfig();
  std::size_t n = 0;
  for (const auto& m : scenario::metricNames()) n += c.gated(m) ? 1 : 0;
  return n;
}

const GateRow* findRow(const GateReport& r, const std::string& id, const std::string& metric) {
  for (const auto& row : r.rows) {
    if (row.case_id == id && row.metric == metric) return &row;
  }
  return nullptr;
}

using test_support::errorOf;

// Two suite folders "smoke" with cases a and b; `edit` changes the current side.
struct Pair {
  fs::path base, cur;
};
Pair makePair(const std::string& name, const std::function<void(std::vector<Case>&)>& edit = {}) {
  Pair p{freshDir(name + "_base"), freshDir(name + "_cur")};
  std::vector<Case> cases = {Case("a"), Case("b")};
  writeSuite(p.base, "smoke", cases);
  if (edit) edit(cases);
  writeSuite(p.cur, "smoke", cases);
  return p;
}

GateReport gatePair(const Pair& p, const GateConfig& c = defaultGateConfig()) {
  return gateFolders(p.cur.string(), p.base.string(), c);
}

TEST(Gate, IdenticalFoldersPass) {
  const auto p = makePair("identical");
  const auto r = gatePair(p);
  EXPECT_TRUE(r.pass());
  EXPECT_EQ(r.exitCode(), 0);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  EXPECT_EQ(r.rows.size(), 2 * (1 + gatedMetricCount()));
  EXPECT_EQ(r.count(Verdict::kOk), r.rows.size());
  EXPECT_EQ(r.kind, "suite");
  EXPECT_EQ(r.name, "smoke");
}

TEST(Gate, RegressionBeyondToleranceFails) {
  // lateral_rms_m 0.0100 may grow by max(0.002, 10%) = 0.002, to 0.012.
  const auto p = makePair("regress", [](auto& cases) { cases[0].metrics["lateral_rms_m"] = 0.0125; });
  const auto r = gatePair(p);
  EXPECT_FALSE(r.pass());
  EXPECT_EQ(r.exitCode(), 1);
  EXPECT_EQ(r.count(Verdict::kRegressed), 1u);
  const GateRow* row = findRow(r, "a", "lateral_rms_m");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->verdict, Verdict::kRegressed);
  EXPECT_NEAR(row->limit, 0.012, 1e-12);
  ASSERT_TRUE(row->delta());
  EXPECT_NEAR(*row->delta(), 0.0025, 1e-12);
  EXPECT_NE(row->message.find("expected <= 0.012"), std::string::npos) << row->message;
  EXPECT_NE(row->message.find("actual 0.0125"), std::string::npos) << row->message;
  EXPECT_EQ(findRow(r, "b", "lateral_rms_m")->verdict, Verdict::kOk);
}

TEST(Gate, WithinTolerancePasses) {
  const auto p = makePair("within", [](auto& cases) {
    cases[0].metrics["lateral_rms_m"] = 0.0119;
    cases[1].metrics["lateral_rms_m"] = 0.012;  // exactly at the limit
    cases[0].metrics["cmd_jitter_std_rad_s"] = 0.089;  // 0.08 + max(0.01, 8%)
  });
  const auto r = gatePair(p);
  EXPECT_TRUE(r.pass()) << gateTable(r, true);
  EXPECT_EQ(r.count(Verdict::kRegressed), 0u);
}

TEST(Gate, RelativeToleranceScalesWithTheBaseline) {
  // A large baseline: 10% of 0.1 = 0.01 > abs 0.002.
  Pair p{freshDir("rel_base"), freshDir("rel_cur")};
  std::vector<Case> cases = {Case("a")};
  cases[0].metrics["lateral_rms_m"] = 0.1;
  writeSuite(p.base, "smoke", cases);
  cases[0].metrics["lateral_rms_m"] = 0.109;
  writeSuite(p.cur, "smoke", cases);
  EXPECT_TRUE(gatePair(p).pass());
  cases[0].metrics["lateral_rms_m"] = 0.111;
  writeSuite(p.cur, "smoke", cases);
  EXPECT_EQ(findRow(gatePair(p), "a", "lateral_rms_m")->verdict, Verdict::kRegressed);
}

TEST(Gate, ImprovementIsNotAFailure) {
  const auto p = makePair("improve", [](auto& cases) { cases[0].metrics["lateral_rms_m"] = 0.005; });
  const auto r = gatePair(p);
  EXPECT_TRUE(r.pass());
  EXPECT_EQ(r.exitCode(), 0);
  EXPECT_EQ(findRow(r, "a", "lateral_rms_m")->verdict, Verdict::kImproved);
  EXPECT_EQ(r.count(Verdict::kImproved), 1u);
}

TEST(Gate, CompletedDropsAndCollisionsRise) {
  const auto p = makePair("completed", [](auto& cases) {
    cases[0].metrics["completed"] = 0.0;
    cases[1].metrics["collisions"] = 1.0;
  });
  const auto r = gatePair(p);
  EXPECT_EQ(findRow(r, "a", "completed")->verdict, Verdict::kRegressed);
  EXPECT_EQ(findRow(r, "b", "collisions")->verdict, Verdict::kRegressed);
  EXPECT_EQ(r.exitCode(), 1);
  // And back: completing again and fewer collisions are improvements.
  const auto back = gateFolders(p.base.string(), p.cur.string(), defaultGateConfig());
  EXPECT_EQ(findRow(back, "a", "completed")->verdict, Verdict::kImproved);
  EXPECT_EQ(findRow(back, "b", "collisions")->verdict, Verdict::kImproved);
  EXPECT_TRUE(back.pass());
}

TEST(Gate, WallClockAndInformationalMetricsAreNotCompared) {
  const auto p = makePair("wallclock", [](auto& cases) {
    cases[0].wall_time_s = 1000.0;  // a much slower machine
    cases[0].metrics["duration_s"] = 99.0;
  });
  const auto r = gatePair(p);
  EXPECT_TRUE(r.pass());
  EXPECT_EQ(findRow(r, "a", "duration_s"), nullptr);
  EXPECT_EQ(findRow(r, "a", "wall_time_s"), nullptr);
  EXPECT_EQ(findRow(r, "a", "real_time_factor"), nullptr);
}

TEST(Gate, NonFiniteValues) {
  const auto p = makePair("nan", [](auto& cases) { cases[0].metrics["yaw_rms_rad"] = std::nan(""); });
  const auto r = gatePair(p);
  const GateRow* row = findRow(r, "a", "yaw_rms_rad");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->verdict, Verdict::kRegressed);
  ASSERT_TRUE(row->current);
  EXPECT_TRUE(std::isnan(*row->current));
  EXPECT_TRUE(gateJson(r)["rows"].is_array());
}

TEST(Gate, MissingCasesOnEitherSideAreBadInputAndNamed) {
  Pair p{freshDir("missing_base"), freshDir("missing_cur")};
  writeSuite(p.base, "smoke", {Case("a"), Case("b")});
  writeSuite(p.cur, "smoke", {Case("b"), Case("c")});
  const auto r = gatePair(p);
  EXPECT_EQ(r.exitCode(), 2);
  EXPECT_FALSE(r.pass());
  EXPECT_EQ(r.missing_in_current, std::vector<std::string>{"a"});
  EXPECT_EQ(r.missing_in_baseline, std::vector<std::string>{"c"});
  ASSERT_NE(findRow(r, "a", "*"), nullptr);
  EXPECT_EQ(findRow(r, "a", "*")->verdict, Verdict::kMissing);
  EXPECT_EQ(findRow(r, "c", "*")->verdict, Verdict::kMissing);
  EXPECT_EQ(findRow(r, "b", "lateral_rms_m")->verdict, Verdict::kOk);
  std::string warnings;
  for (const auto& w : r.warnings) warnings += w + "\n";
  EXPECT_NE(warnings.find("missing in the current results: a"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("missing in the baseline: c"), std::string::npos) << warnings;
  const std::string table = gateTable(r);
  EXPECT_NE(table.find("case a of the baseline is missing"), std::string::npos) << table;
}

TEST(Gate, MissingMetricIsBadInput) {
  const auto p = makePair("missing_metric", [](auto& cases) { cases[0].metrics.erase("yaw_rms_rad"); });
  const auto r = gatePair(p);
  EXPECT_EQ(findRow(r, "a", "yaw_rms_rad")->verdict, Verdict::kMissing);
  EXPECT_EQ(r.exitCode(), 2);
}

TEST(Gate, CaseWhoseCriteriaFailedFailsTheGate) {
  const auto p = makePair("criteria", [](auto& cases) {
    cases[1].pass = false;
    cases[1].criterion_actual = 0.041;
  });
  const auto r = gatePair(p);
  EXPECT_EQ(r.exitCode(), 1);
  EXPECT_EQ(r.count(Verdict::kCriteriaFailed), 1u);
  const GateRow* row = findRow(r, "b", "criteria");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->verdict, Verdict::kCriteriaFailed);
  EXPECT_EQ(*row->baseline, 1.0);
  EXPECT_EQ(*row->current, 0.0);
  EXPECT_NE(row->message.find("lateral_rms_m <= 0.03: actual 0.041"), std::string::npos) << row->message;
  EXPECT_EQ(findRow(r, "a", "criteria")->verdict, Verdict::kOk);
}

TEST(Gate, FailedRunReasonIsReported) {
  const auto p = makePair("failed_run", [](auto& cases) {
    cases[0].pass = false;
    cases[0].status = "failed";
    cases[0].reason = "the car left the world";
  });
  const auto r = gatePair(p);
  EXPECT_NE(findRow(r, "a", "criteria")->message.find("run failed: the car left the world"), std::string::npos);
}

TEST(Gate, ConfigHashOrVersionChangeWarnsButDoesNotFail) {
  const auto p = makePair("hash", [](auto& cases) { cases[0].config["controller"] = "stanley"; });
  auto r = gatePair(p);
  EXPECT_TRUE(r.pass());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("case a: config_sha256 differs"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("the scenario changed"), std::string::npos);

  // A different carbench version in the baseline's result.json.
  const fs::path f = p.base / "b" / "result.json";
  Json j = core::loadJsonFile(f.string());
  j["version"] = "0.0.1";
  std::ofstream(f) << j.dump(2);
  r = gatePair(p);
  EXPECT_TRUE(r.pass());
  bool found = false;
  for (const auto& w : r.warnings) found = found || w.find("case b: version differs from the baseline's: 0.0.1") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(Gate, StrictConfigFailsAChangedScenario) {
  const auto p = makePair("strict", [](auto& cases) { cases[0].config["controller"] = "stanley"; });
  GateConfig c = defaultGateConfig();
  c.strict_config = true;
  const auto r = gatePair(p, c);
  EXPECT_FALSE(r.pass());
  EXPECT_EQ(r.exitCode(), 1);
  const GateRow* row = findRow(r, "a", "config_sha256");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->verdict, Verdict::kRegressed);
  EXPECT_NE(row->message.find("baseline update"), std::string::npos) << row->message;
  EXPECT_EQ(findRow(r, "b", "config_sha256"), nullptr) << "an unchanged case has no such row";
  EXPECT_TRUE(r.warnings.empty()) << "the change is a failure, not also a warning";
}

TEST(Gate, CommitsAreReportedNotWarned) {
  const auto p = makePair("commits");
  const fs::path f = p.base / "a" / "result.json";
  Json j = core::loadJsonFile(f.string());
  EXPECT_EQ(j.value("commit", std::string()), scenario::commitId()) << "result.json records the commit";
  j["commit"] = "0123456789ab";
  std::ofstream(f) << j.dump(2);
  const auto r = gatePair(p);
  EXPECT_TRUE(r.pass());
  EXPECT_TRUE(r.warnings.empty());
  const std::string current = scenario::commitId();
  EXPECT_EQ(r.baseline_commit, current < "0123456789ab" ? current + ", 0123456789ab" : "0123456789ab, " + current);
  EXPECT_EQ(r.current_commit, current);
  EXPECT_NE(gateTable(r).find("code: baseline run at commit " + r.baseline_commit + ", current at commit " + current),
            std::string::npos);
  EXPECT_EQ(gateJson(r)["commits"]["current"], current);
}

TEST(Gate, BaselineFromAnotherSuiteIsBadInput) {
  Pair p{freshDir("other_base"), freshDir("other_cur")};
  writeSuite(p.base, "standard", {Case("a")});
  writeSuite(p.cur, "smoke", {Case("a")});
  const std::string e = errorOf([&] { gatePair(p); });
  EXPECT_NE(e.find("'standard'"), std::string::npos) << e;
  EXPECT_NE(e.find("'smoke'"), std::string::npos) << e;
  // A run folder against a suite baseline.
  const std::string k = errorOf([&] { gateFolders((p.cur / "a").string(), p.base.string(), defaultGateConfig()); });
  EXPECT_NE(k.find("is a run folder"), std::string::npos) << k;
}

TEST(Gate, MalformedFoldersAreBadInput) {
  const auto p = makePair("malformed");
  std::ofstream(p.cur / "a" / "result.json") << R"({"scenario": "a", "metrics": [1, 2], "pass": true})";
  EXPECT_NE(errorOf([&] { gatePair(p); }).find("metrics"), std::string::npos);
  std::ofstream(p.cur / "a" / "result.json") << R"({"scenario": 7, "metrics": {}, "pass": true})";
  EXPECT_NE(errorOf([&] { gatePair(p); }).find(p.cur.string()), std::string::npos);
  std::ofstream(p.cur / "a" / "result.json") << R"({"scenario": "a", "metrics": {"lateral_rms_m": "small"}, "pass": true})";
  EXPECT_NE(errorOf([&] { gatePair(p); }).find("metrics.lateral_rms_m"), std::string::npos);
  std::ofstream(p.cur / "a" / "result.json") << R"({"scenario": "a", "metrics": {)";
  EXPECT_NE(errorOf([&] { gatePair(p); }).find("result.json"), std::string::npos);
  EXPECT_NE(errorOf([&] { gateFolders((p.cur / "nope").string(), p.base.string(), defaultGateConfig()); }).find("nope"),
            std::string::npos);
}

TEST(Gate, SweepFoldersGateByCaseId) {
  auto sweep = [](const fs::path& d, double c2_lateral, const std::string& name = "lag") {
    std::ofstream(d / "sweep.json") << Json{{"sweep", name}, {"sweep_sha256", "abc"}, {"cases", Json::array()}}.dump();
    std::ofstream out(d / "cases.jsonl");
    for (const auto& [id, lat] : std::vector<std::pair<std::string, double>>{{"c1", 0.01}, {"c2", c2_lateral}}) {
      Case c(id);
      c.metrics["lateral_rms_m"] = lat;
      out << Json{{"id", id}, {"params", {{"car.motor.tau_s", 0.08}}}, {"seed", 1}, {"result", c.resultJson()}}.dump() << "\n";
    }
  };
  const auto base = freshDir("sweep_base"), cur = freshDir("sweep_cur");
  sweep(base, 0.01);
  sweep(cur, 0.02);
  const auto r = gateFolders(cur.string(), base.string(), defaultGateConfig());
  EXPECT_EQ(r.kind, "sweep");
  EXPECT_EQ(findRow(r, "c2", "lateral_rms_m")->verdict, Verdict::kRegressed);
  EXPECT_EQ(findRow(r, "c1", "lateral_rms_m")->verdict, Verdict::kOk);
  EXPECT_EQ(findRow(r, "c1", "lateral_rms_m")->group, "lag");
  sweep(cur, 0.01, "other");
  EXPECT_NE(errorOf([&] { gateFolders(cur.string(), base.string(), defaultGateConfig()); }).find("'other'"), std::string::npos);
}

// A BARN-like sweep: 40 cases, nav_success 1 except `failed` cases.
void outcomeSweep(const fs::path& d, const std::set<int>& failed) {
  std::ofstream(d / "sweep.json") << Json{{"sweep", "barn"}, {"sweep_sha256", "abc"}, {"cases", Json::array()}}.dump();
  std::ofstream out(d / "cases.jsonl");
  for (int i = 0; i < 40; ++i) {
    Case c(fmt::format("c{:02d}", i));
    const bool ok = failed.count(i) == 0;
    c.metrics["nav_success"] = ok ? 1.0 : 0.0;
    c.pass = ok;
    out << Json{{"id", c.id}, {"params", {{"world.file", fmt::format("barn:{}", i)}}}, {"seed", 1}, {"result", c.resultJson()}}.dump()
        << "\n";
  }
}

TEST(Gate, SweepOutcomesAreGatedAsBinomialRates) {
  const auto base = freshDir("rate_base"), cur = freshDir("rate_cur");
  outcomeSweep(base, {3});  // 39 of 40
  // One case flips each way: the rate is the same, the changes are listed, nothing fails.
  outcomeSweep(cur, {5});
  auto r = gateFolders(cur.string(), base.string(), defaultGateConfig());
  EXPECT_TRUE(r.pass()) << gateTable(r, true);
  EXPECT_TRUE(r.warnings.empty()) << "a case failing in the baseline is part of a rate, not a warning";
  const GateRow* rate = findRow(r, "(rate)", "nav_success");
  ASSERT_NE(rate, nullptr);
  EXPECT_DOUBLE_EQ(*rate->baseline, 39.0 / 40.0);
  // p = 40/42, allowed = 2 sqrt(p (1 - p) / 40) = 0.0674: two cases of 40 more may fail.
  EXPECT_NEAR(rate->tolerance->abs, 2.0 * std::sqrt((40.0 / 42.0) * (2.0 / 42.0) / 40.0), 1e-12);
  EXPECT_EQ(findRow(r, "c05", "nav_success")->verdict, Verdict::kOk);
  EXPECT_NE(findRow(r, "c05", "nav_success")->message.find("outcome changed: 1 -> 0"), std::string::npos);
  EXPECT_NE(rate->message.find("c05 (1 -> 0)"), std::string::npos) << rate->message;
  EXPECT_NE(findRow(r, "(rate)", "criteria"), nullptr);
  // Three more failures (36 of 40) is beyond the tolerance: the rate regresses.
  outcomeSweep(cur, {3, 5, 6, 7});
  r = gateFolders(cur.string(), base.string(), defaultGateConfig());
  EXPECT_EQ(r.exitCode(), 1);
  EXPECT_EQ(findRow(r, "(rate)", "nav_success")->verdict, Verdict::kRegressed);
  EXPECT_EQ(findRow(r, "(rate)", "criteria")->verdict, Verdict::kRegressed);
}

TEST(GateConfig, DefaultsCoverEveryMetric) {
  const GateConfig c = defaultGateConfig();
  for (const auto& m : scenario::metricNames()) EXPECT_EQ(c.metrics.count(m), 1u) << m;
  EXPECT_EQ(c.metrics.at("lateral_rms_m").abs, 0.002);
  EXPECT_EQ(c.metrics.at("lateral_rms_m").rel, 0.10);
  EXPECT_EQ(c.metrics.at("lateral_rms_m").direction, Direction::kLowerIsBetter);
  EXPECT_EQ(c.metrics.at("completed").direction, Direction::kHigherIsBetter);
  EXPECT_EQ(c.metrics.at("collisions").direction, Direction::kLowerIsBetter);
  EXPECT_FALSE(c.gated("duration_s"));
  EXPECT_FALSE(c.gated("wall_time_s"));
  // Every metric a run can produce has a real tolerance: none of a gated suite is "unknown" or
  // silently informational, but the two that describe the input (run length, the world's path).
  for (const auto& m : scenario::criterionMetrics()) {
    ASSERT_EQ(c.metrics.count(m), 1u) << m;
    if (m != "duration_s" && m != "nav_reference_length_m") {
      EXPECT_TRUE(c.gated(m)) << m << " has no default tolerance";
    }
  }
}

TEST(GateConfig, CompareMetricDirections) {
  const Tolerance lower{0.1, 0.0, Direction::kLowerIsBetter};
  const Tolerance higher{0.1, 0.0, Direction::kHigherIsBetter};
  const Tolerance both{0.1, 0.0, Direction::kTwoSided};
  double limit = 0;
  EXPECT_EQ(compareMetric(1.0, 1.2, lower, &limit), Verdict::kRegressed);
  EXPECT_DOUBLE_EQ(limit, 1.1);
  EXPECT_EQ(compareMetric(1.0, 0.8, lower), Verdict::kImproved);
  EXPECT_EQ(compareMetric(1.0, 0.8, higher, &limit), Verdict::kRegressed);
  EXPECT_DOUBLE_EQ(limit, 0.9);
  EXPECT_EQ(compareMetric(1.0, 1.2, higher), Verdict::kImproved);
  EXPECT_EQ(compareMetric(1.0, 1.05, higher), Verdict::kOk);
  EXPECT_EQ(compareMetric(1.0, 0.8, both), Verdict::kRegressed);
  EXPECT_EQ(compareMetric(1.0, 1.2, both), Verdict::kRegressed);
  EXPECT_EQ(compareMetric(1.0, 1.05, both), Verdict::kOk);
  EXPECT_EQ(compareMetric(std::nan(""), std::nan(""), lower), Verdict::kOk);
  EXPECT_EQ(compareMetric(std::nan(""), 1.0, lower), Verdict::kImproved);
  EXPECT_EQ(compareMetric(5.0, 100.0, Tolerance{0, 0, Direction::kInformational}), Verdict::kOk);
}

TEST(GateConfig, FileOverridesAndIgnores) {
  const auto p = makePair("override", [](auto& cases) {
    cases[0].metrics["lateral_rms_m"] = 0.0125;
    cases[0].metrics["cmd_jitter_std_rad_s"] = 0.5;
  });
  EXPECT_EQ(gatePair(p).count(Verdict::kRegressed), 2u);
  const GateConfig c = parseGateConfig(Json::parse(R"({"description": "looser lateral",
      "metrics": {"lateral_rms_m": {"abs": 0.003}}, "ignore": ["cmd_jitter_std_rad_s", "wall_time_s"]})"),
                                       "gate.json");
  EXPECT_EQ(c.metrics.at("lateral_rms_m").abs, 0.003);
  EXPECT_EQ(c.metrics.at("lateral_rms_m").rel, 0.10) << "fields not named keep their defaults";
  const auto r = gatePair(p, c);
  EXPECT_TRUE(r.pass()) << gateTable(r, true);
  EXPECT_EQ(findRow(r, "a", "cmd_jitter_std_rad_s"), nullptr);
  EXPECT_EQ(r.gate_file, "gate.json");
  // Gating an informational metric needs a direction.
  const GateConfig d = parseGateConfig(Json::parse(R"({"metrics": {"duration_s": {"abs": 0.5, "direction": "two_sided"}}})"), "g.json");
  EXPECT_TRUE(d.gated("duration_s"));
}

TEST(GateConfig, ParseErrorsNameFileAndKey) {
  auto err = [](const std::string& text) {
    return errorOf([&] { parseGateConfig(Json::parse(text), "my_gate.json"); });
  };
  auto expectIn = [](const std::string& e, const std::string& what) {
    EXPECT_NE(e.find("my_gate.json"), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expectIn(err(R"({"metric": {}})"), "metric: unknown key");
  expectIn(err(R"([1])"), "expected a JSON object");
  expectIn(err(R"({"metrics": {"lateral_rsm_m": {"abs": 1}}})"), "metrics.lateral_rsm_m: unknown metric");
  expectIn(err(R"({"metrics": {"lateral_rms_m": {"abs": -1}}})"), "metrics.lateral_rms_m.abs");
  expectIn(err(R"({"metrics": {"lateral_rms_m": {"rel": "10%"}}})"), "metrics.lateral_rms_m.rel");
  expectIn(err(R"({"metrics": {"lateral_rms_m": {"abz": 1}}})"), "metrics.lateral_rms_m.abz: unknown key");
  expectIn(err(R"({"metrics": {"lateral_rms_m": {"direction": "down"}}})"), "metrics.lateral_rms_m.direction");
  expectIn(err(R"({"metrics": {"lateral_rms_m": 0.1}})"), "metrics.lateral_rms_m");
  expectIn(err(R"({"metrics": {"duration_s": {"abs": 1}}})"), "metrics.duration_s: informational");
  expectIn(err(R"({"ignore": ["lateral_rms"]})"), "ignore[0]: unknown metric lateral_rms");
  expectIn(err(R"({"ignore": [3]})"), "ignore[0]");
  expectIn(err(R"({"ignore": "lateral_rms_m"})"), "ignore");
  expectIn(err(R"({"metrics": {"yaw_rms_rad": {"abs": 1}}, "ignore": ["yaw_rms_rad"]})"), "ignore[0]: yaw_rms_rad");
  const auto d = freshDir("gate_file");
  std::ofstream(d / "broken.json") << R"({"metrics": )";
  EXPECT_NE(errorOf([&] { loadGateConfig((d / "broken.json").string()); }).find("broken.json"), std::string::npos);
  EXPECT_NE(errorOf([&] { loadGateConfig((d / "absent.json").string()); }).find("absent.json"), std::string::npos);
}

TEST(Gate, GateJsonHasTheAgreedNames) {
  const auto p = makePair("json", [](auto& cases) {
    cases[0].metrics["lateral_rms_m"] = 0.02;
    cases[1].metrics["lateral_rms_m"] = 0.001;
  });
  const Json j = gateJson(gatePair(p));
  for (const char* k : {"baseline", "current", "pass", "warnings", "rows"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["baseline"], p.base.string());
  EXPECT_EQ(j["current"], p.cur.string());
  EXPECT_EQ(j["pass"], false);
  std::set<std::string> verdicts;
  for (const auto& row : j["rows"]) {
    for (const char* k : {"case", "metric", "baseline", "current", "delta", "tolerance", "verdict"}) {
      ASSERT_TRUE(row.contains(k)) << k;
    }
    verdicts.insert(row["verdict"].get<std::string>());
    if (row["case"] == "a" && row["metric"] == "lateral_rms_m") {
      EXPECT_EQ(row["verdict"], "regressed");
      EXPECT_DOUBLE_EQ(row["baseline"].get<double>(), 0.01);
      EXPECT_DOUBLE_EQ(row["current"].get<double>(), 0.02);
      EXPECT_DOUBLE_EQ(row["delta"].get<double>(), 0.01);
      EXPECT_EQ(row["tolerance"]["abs"], 0.002);
      EXPECT_EQ(row["tolerance"]["rel"], 0.1);
      EXPECT_EQ(row["tolerance"]["direction"], "lower_is_better");
      EXPECT_DOUBLE_EQ(row["tolerance"]["limit"].get<double>(), 0.012);
    }
    if (row["metric"] == "criteria") {
      EXPECT_TRUE(row["tolerance"].is_null());
    }
  }
  EXPECT_EQ(verdicts, (std::set<std::string>{"ok", "regressed", "improved"}));
}

// --- JUnit: a minimal XML reader, enough to check the structure a CI reporter walks. ---

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::vector<XmlNode> children;
  std::string text;

  std::vector<const XmlNode*> all(const std::string& n) const {
    std::vector<const XmlNode*> out;
    for (const auto& c : children) {
      if (c.name == n) out.push_back(&c);
    }
    return out;
  }
};

class XmlReader {
 public:
  explicit XmlReader(std::string s) : s_(std::move(s)) {}

  XmlNode document() {
    skipProlog();
    XmlNode root = element();
    skipSpace();
    if (i_ != s_.size()) throw std::runtime_error("content after the root element");
    return root;
  }

 private:
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void skipProlog() {
    skipSpace();
    if (s_.compare(i_, 5, "<?xml") == 0) {
      const auto e = s_.find("?>", i_);
      if (e == std::string::npos) throw std::runtime_error("unterminated declaration");
      i_ = e + 2;
    }
    skipSpace();
  }
  std::string decode(const std::string& t) {
    std::string out;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] == '<') throw std::runtime_error("raw < in text");
      if (t[k] != '&') {
        out += t[k];
        continue;
      }
      const auto semi = t.find(';', k);
      if (semi == std::string::npos) throw std::runtime_error("unterminated entity");
      const std::string ent = t.substr(k + 1, semi - k - 1);
      static const std::map<std::string, std::string> named = {{"amp", "&"}, {"lt", "<"}, {"gt", ">"}, {"quot", "\""}, {"apos", "'"}};
      if (auto it = named.find(ent); it != named.end()) {
        out += it->second;
      } else if (ent.size() > 1 && ent[0] == '#') {
        out += static_cast<char>(std::stoi(ent.substr(1)));
      } else {
        throw std::runtime_error("unknown entity " + ent);
      }
      k = semi;
    }
    return out;
  }
  std::string name() {
    const std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '_' || s_[i_] == ':')) ++i_;
    if (b == i_) throw std::runtime_error("expected a name at " + std::to_string(b));
    return s_.substr(b, i_ - b);
  }
  XmlNode element() {
    if (s_[i_] != '<') throw std::runtime_error("expected <");
    ++i_;
    XmlNode n;
    n.name = name();
    for (;;) {
      skipSpace();
      if (s_.compare(i_, 2, "/>") == 0) {
        i_ += 2;
        return n;
      }
      if (s_[i_] == '>') {
        ++i_;
        break;
      }
      const std::string key = name();
      if (s_[i_] != '=' || s_[i_ + 1] != '"') throw std::runtime_error("expected =\" after " + key);
      i_ += 2;
      const auto e = s_.find('"', i_);
      if (e == std::string::npos) throw std::runtime_error("unterminated attribute");
      if (!n.attrs.emplace(key, decode(s_.substr(i_, e - i_))).second) throw std::runtime_error("duplicate attribute " + key);
      i_ = e + 1;
    }
    for (;;) {
      const auto lt = s_.find('<', i_);
      if (lt == std::string::npos) throw std::runtime_error("unterminated element " + n.name);
      n.text += decode(s_.substr(i_, lt - i_));
      i_ = lt;
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        if (name() != n.name) throw std::runtime_error("mismatched end tag for " + n.name);
        skipSpace();
        if (s_[i_] != '>') throw std::runtime_error("expected >");
        ++i_;
        return n;
      }
      n.children.push_back(element());
    }
  }

  std::string s_;
  std::size_t i_ = 0;
};

std::size_t attrCount(const XmlNode& n, const std::string& key) { return std::stoul(n.attrs.at(key)); }

TEST(Junit, ParsesBackWithOneTestcasePerCaseAndMetric) {
  const auto p = makePair("junit", [](auto& cases) {
    cases[0].metrics["lateral_rms_m"] = 0.05;
    cases[1].pass = false;
  });
  const GateReport r = gatePair(p);
  const std::string xml = junitXml(r);
  XmlNode root;
  ASSERT_NO_THROW(root = XmlReader(xml).document()) << xml;
  EXPECT_EQ(root.name, "testsuites");
  EXPECT_EQ(attrCount(root, "tests"), r.rows.size());
  EXPECT_EQ(attrCount(root, "failures"), 2u);
  EXPECT_EQ(attrCount(root, "errors"), 0u);
  const auto suites = root.all("testsuite");
  ASSERT_EQ(suites.size(), 1u);
  EXPECT_EQ(suites[0]->attrs.at("name"), "smoke");
  const auto cases = suites[0]->all("testcase");
  EXPECT_EQ(cases.size(), 2 * (1 + gatedMetricCount()));
  EXPECT_EQ(attrCount(*suites[0], "tests"), cases.size());
  std::set<std::pair<std::string, std::string>> seen;
  std::size_t failures = 0;
  for (const XmlNode* tc : cases) {
    EXPECT_TRUE(seen.insert({tc->attrs.at("classname"), tc->attrs.at("name")}).second) << "one testcase per case and metric";
    for (const XmlNode* f : tc->all("failure")) {
      ++failures;
      EXPECT_FALSE(f->attrs.at("message").empty());
      if (tc->attrs.at("name") == "lateral_rms_m") {
        EXPECT_EQ(tc->attrs.at("classname"), "smoke.a");
        EXPECT_EQ(f->attrs.at("type"), "regressed");
        EXPECT_NE(f->attrs.at("message").find("expected <= 0.012"), std::string::npos);
        EXPECT_NE(f->attrs.at("message").find("actual 0.05"), std::string::npos);
      } else {
        EXPECT_EQ(tc->attrs.at("name"), "criteria");
        EXPECT_EQ(f->attrs.at("type"), "criteria_failed");
      }
    }
  }
  EXPECT_EQ(failures, 2u);
  EXPECT_EQ(attrCount(*suites[0], "failures"), 2u);
}

TEST(Junit, MissingCasesAreErrorsAndTextIsEscaped) {
  Pair p{freshDir("junit_missing_base"), freshDir("junit_missing_cur")};
  writeSuite(p.base, "smoke", {Case("a"), Case("b")});
  writeSuite(p.cur, "smoke", {Case("a")});
  GateReport r = gatePair(p);
  r.warnings.push_back("odd <text> & \"quotes\"\x01");
  r.rows[1].message = "a <b> & 'c'\nline two";
  r.rows[1].verdict = Verdict::kRegressed;
  const XmlNode root = XmlReader(junitXml(r)).document();
  EXPECT_EQ(attrCount(root, "errors"), 1u);
  EXPECT_EQ(attrCount(root, "failures"), 1u);
  std::size_t errors = 0;
  for (const XmlNode* tc : root.all("testsuite")[0]->all("testcase")) {
    for (const XmlNode* e : tc->all("error")) {
      ++errors;
      EXPECT_EQ(tc->attrs.at("classname"), "smoke.b");
      EXPECT_NE(e->attrs.at("message").find("case b"), std::string::npos);
    }
    for (const XmlNode* f : tc->all("failure")) EXPECT_EQ(f->attrs.at("message"), "a <b> & 'c'\nline two");
  }
  EXPECT_EQ(errors, 1u);
  const auto out = root.all("testsuite")[0]->all("system-out");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(out[0]->text.find("odd <text> & \"quotes\"?"), std::string::npos) << out[0]->text;
}

TEST(Junit, OneTestsuitePerGroup) {
  GateReport r;
  r.name = "x";
  for (const char* g : {"g1", "g2", "g1"}) {
    GateRow row;
    row.group = g;
    row.case_id = "c";
    row.metric = std::string("m") + g;
    r.rows.push_back(row);
  }
  const XmlNode root = XmlReader(junitXml(r)).document();
  const auto suites = root.all("testsuite");
  ASSERT_EQ(suites.size(), 2u);
  EXPECT_EQ(suites[0]->all("testcase").size(), 2u);
  EXPECT_EQ(suites[1]->all("testcase").size(), 1u);
  EXPECT_EQ(attrCount(root, "tests"), 3u);
  // An empty comparison is still a valid file.
  EXPECT_NO_THROW(XmlReader(junitXml(GateReport{})).document());
}

TEST(Gate, MarkdownListsRegressionsFirst) {
  const auto p = makePair("markdown", [](auto& cases) {
    cases[1].metrics["lateral_rms_m"] = 0.001;   // improved (listed later)
    cases[1].metrics["yaw_rms_rad"] = 0.5;       // regressed
    cases[0].pass = false;                       // criteria failed
    cases[0].config["changed"] = true;           // a warning
  });
  const std::string md = gateMarkdown(gatePair(p));
  const auto head = md.find("FAIL");
  const auto regressions = md.find("### Regressions (2)");
  const auto warnings = md.find("### Warnings");
  const auto improvements = md.find("### Improvements (1)");
  const auto details = md.find("<details>");
  ASSERT_NE(regressions, std::string::npos) << md;
  ASSERT_NE(warnings, std::string::npos) << md;
  ASSERT_NE(improvements, std::string::npos) << md;
  ASSERT_NE(details, std::string::npos) << md;
  EXPECT_LT(head, regressions);
  EXPECT_LT(regressions, warnings);
  EXPECT_LT(warnings, improvements);
  EXPECT_LT(improvements, details);
  // Inside the regressions table: criteria failures, then regressions.
  const auto crit = md.find("| a | criteria |");
  const auto yaw = md.find("| b | yaw_rms_rad |");
  EXPECT_LT(regressions, crit);
  EXPECT_LT(crit, yaw);
  EXPECT_LT(yaw, warnings);
  EXPECT_NE(md.find("**regressed**"), std::string::npos);

  const std::string ok = gateMarkdown(gatePair(makePair("markdown_ok")));
  EXPECT_NE(ok.find("PASS"), std::string::npos);
  EXPECT_NE(ok.find("No regressions."), std::string::npos);
}

TEST(Gate, TableHasTheColumnsAndASummary) {
  const auto p = makePair("table", [](auto& cases) { cases[0].metrics["lateral_rms_m"] = 0.02; });
  const auto r = gatePair(p);
  const std::string t = gateTable(r);
  // Each line with runs of spaces collapsed.
  std::vector<std::string> lines;
  std::istringstream in(t);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string w, joined;
    while (words >> w) joined += (joined.empty() ? "" : " ") + w;
    lines.push_back(joined);
  }
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "case metric baseline current delta verdict");
  EXPECT_NE(std::find(lines.begin(), lines.end(), "a lateral_rms_m 0.01 0.02 +0.01 (+100.0%) regressed"), lines.end()) << t;
  EXPECT_NE(std::find(lines.begin(), lines.end(), "a yaw_rms_rad 0.02 0.02 0 ok"), lines.end()) << t;
  EXPECT_NE(t.find("FAIL"), std::string::npos);
  EXPECT_NE(t.find("1 regressed"), std::string::npos);
  const std::string brief = gateTable(r, true);
  EXPECT_EQ(brief.find(" ok\n"), std::string::npos) << brief;
}

}  // namespace
}  // namespace carbench::batch

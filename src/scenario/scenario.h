// A scenario: world, car, sensors, driver, estimator, controller, path, duration, seed and
// pass/fail criteria, parsed strictly from JSON. Top-level keys: name, description, world, car,
// sensors, driver, estimator, controller, planner, path, duration_s, seed, scoring, criteria.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/params.h"
#include "planning/navigator.h"
#include "planning/trajectory.h"
#include "scenario/metrics.h"
#include "sim/simulator.h"
#include "slam/localization.h"

namespace carbench::scenario {

// Runner-level keys of the "controller" object (the rest goes to the controller itself).
struct ControllerTiming {
  double rate_hz = 50.0;
  double phase_s = 0.0;
  double compute_latency_s = 0.02;
  double start_delay_s = 1.0;

  template <class V>
  void visit(V& v) {
    v.num("rate_hz", rate_hz, {.unit = "Hz", .min = 1, .max = 1000, .doc = "control loop rate"});
    v.num("phase_s", phase_s, {.unit = "s", .min = 0, .max = 1, .doc = "time of the first control tick"});
    v.num("compute_latency_s", compute_latency_s, {.unit = "s", .min = 0, .max = 1, .doc = "time from a tick to publishing its command (controller compute time)"});
    v.num("start_delay_s", start_delay_s, {.unit = "s", .min = 0, .max = 60, .doc = "the car stands still this long first (zero-point calibration); the path's clock starts after it"});
  }
};

// Runner-level keys of the "estimator" object.
struct EstimatorTiming {
  double rate_hz = 100.0;
  double phase_s = 0.0;
  double latency_s = 0.0;

  template <class V>
  void visit(V& v) {
    v.num("rate_hz", rate_hz, {.unit = "Hz", .min = 1, .max = 1000, .doc = "the estimator processes queued messages and publishes an estimate at this rate"});
    v.num("phase_s", phase_s, {.unit = "s", .min = 0, .max = 1, .doc = "time of the first estimator tick"});
    v.num("latency_s", latency_s, {.unit = "s", .min = 0, .max = 1, .doc = "time from an estimator tick to its estimate being available"});
  }
};

struct Criterion {
  std::string metric;
  std::string op;  // "max": actual <= expected; "min": actual >= expected
  double expected = 0.0;
  // Not written in the scenario: a path-following run fails on a collision (collisions <= 0)
  // unless its criteria name "collisions" themselves (e.g. {"collisions": {"max": 3}}).
  bool implicit = false;
};

// One entry of "criteria" as written: {"lateral_rms_m": {"max": 0.03}}; at least one bound.
struct CriterionBounds {
  std::optional<double> max;
  std::optional<double> min;

  template <class V>
  void visit(V& v) {
    v.num("max", max, {.unit = "", .doc = "pass when the metric is <= this"});
    v.num("min", min, {.unit = "", .doc = "pass when the metric is >= this"});
  }
  void validate(const core::ParamCheck& check) const;
};

// A goal pose as written in "goal": {"x": m, "y": m, "yaw": rad}; x and y are required.
struct GoalPose {
  std::optional<double> x;
  std::optional<double> y;
  double yaw = 0.0;

  template <class V>
  void visit(V& v) {
    v.num("x", x, {.unit = "m", .min = -1e4, .max = 1e4, .doc = "goal x in the world frame"});
    v.num("y", y, {.unit = "m", .min = -1e4, .max = 1e4, .doc = "goal y in the world frame"});
    v.num("yaw", yaw, {.unit = "rad", .min = -1e4, .max = 1e4, .doc = "goal heading"});
  }
  void validate(const core::ParamCheck& check) const;
};

// "goal" as written: absent (path mode), "world" or a pose.
using GoalValue = std::variant<std::monostate, std::string, GoalPose>;

// Goal mode: the scenario's "goal" instead of a "path": {"x": m, "y": m, "yaw": rad (optional,
// default 0)} in the world frame, or "world" for the goal the world defines (its "goal" site:
// generated corridor/clutter worlds and BARN). The planner {"type": "navigation", ...} drives.
struct GoalSpec {
  bool from_world = false;
  core::Pose2 pose;
};

// The runner's localization key, beside the back end's (as a controller's timing keys).
struct LocalizationUse {
  bool use_for_control = false;
  template <class V>
  void visit(V& v) {
    v.flag("use_for_control", use_for_control, "the controller runs on the map-frame pose (map -> odom applied to the estimator's pose)");
  }
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  // file name, for messages
  sim::SimParams sim;
  core::Json estimator;   // {"type": ..., params} without the runner keys
  core::Json controller;  // {"type": ..., params} without the runner keys
  core::Json planner;     // {"type": "path_follow" | "navigation", params} (run_tasks.h plannerTable())
  ControllerTiming controller_timing;
  EstimatorTiming estimator_timing;
  planning::PathSpec path;
  std::optional<GoalSpec> goal;             // goal mode when set (then `path` is unused)
  ScoringParams scoring;
  double duration_s = 60.0;
  std::int64_t seed = 1;
  std::vector<Criterion> criteria;
  core::Json localization;  // {"type": "none" | "slam" | "amcl", params} without the runner keys (slam::localizationTable())
  LocalizationUse localization_use;
  bool localizes() const { return localization.value("type", "none") != "none"; }
  core::Json resolved;  // the effective configuration, written as config.json
};

// Reads a scenario file, applies `--set` overrides, validates everything (components are
// constructed once), and throws core::ConfigError naming the file and the key.
Scenario loadScenario(const std::string& file, const std::vector<std::string>& overrides = {});
// Every metric a criterion can bound: the scorer's, localization's and navigation's.
std::vector<std::string> criterionMetrics();
Scenario parseScenario(const core::Json& object, const std::string& source);

// A suite: {"name": ..., "scenarios": [{"file": "../x.json", "set": {"duration_s": 5}}, ...]}.
// A suite may also hold a "grid" and "seeds" as a sweep file does (see batch/sweep.h): it is
// then a league of its scenarios, run with `carbench sweep SUITE` (every scenario x the grid's
// product x the seeds); `carbench run` refuses such a suite rather than ignore the grid.
struct SuiteEntry {
  std::string file;                    // resolved relative to the suite file
  std::vector<std::string> overrides;  // key=value, applied after the command line's
};

// A suite entry written as an object: {"file": "../x.json", "set": {"duration_s": 5}}.
struct SuiteEntryFile {
  std::string file;
  std::map<std::string, core::Json> set;

  template <class V>
  void visit(V& v) {
    v.text("file", file, "scenario file, relative to the suite file");
    v.map("set", set, {.item = "key", .doc = "overrides of this entry's scenario keys (as --set), applied after the command line's"});
  }
  void validate(const core::ParamCheck& check) const;
};

// The keys of a suite file as written; loadSuite resolves them into a Suite.
struct SuiteFile {
  std::string name;  // the file name without .json when absent
  std::string description;
  std::vector<std::variant<std::string, SuiteEntryFile>> scenarios;
  core::Json grid = nullptr;
  core::Json seeds = nullptr;

  template <class V>
  void visit(V& v) {
    v.text("name", name, "suite name (results go to results/<name>/); the file name when absent");
    v.text("description", description, "what the suite covers");
    v.list("scenarios", scenarios, {.min_size = 1, .doc = "the scenarios: a file name, or {file, set} to override some of its keys"});
    v.value("grid", grid, "a league: a grid as in a sweep file, swept over every scenario by `carbench sweep`");
    v.value("seeds", seeds, "a league: the seeds as in a sweep file");
  }
  void validate(const core::ParamCheck& check) const;
};
struct Suite {
  std::string name;
  std::string description;
  std::vector<SuiteEntry> entries;
  core::Json grid = nullptr;   // as written, checked by batch::loadSweep
  core::Json seeds = nullptr;  // as written, checked by batch::loadSweep
  bool isLeague() const { return !grid.is_null() || !seeds.is_null(); }
};
bool isSuiteFile(const std::string& file);

// Every key a scenario file can hold, with default, unit, range and meaning: the runner's own,
// the simulation's, the path's, and every controller's and estimator's (for `carbench params`
// and docs/parameters.md).
std::vector<core::ParamDoc> describeScenarioKeys();
// Every key a suite file can hold.
std::vector<core::ParamDoc> describeSuiteKeys();
// Reads a suite file; throws core::ConfigError naming the file and the key.
Suite loadSuite(const std::string& file);
// Every entry's scenario with `sets` and then the entry's own overrides, validated before
// anything runs. Two entries with one name (their results would share a folder) are an error.
std::vector<Scenario> loadSuiteScenarios(const Suite& suite, const std::string& file, const std::vector<std::string>& sets);

}  // namespace carbench::scenario

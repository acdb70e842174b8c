// A scenario: world, car, sensors, driver, estimator, controller, path, duration, seed and
// pass/fail criteria, parsed strictly from JSON. Top-level keys: name, description, world, car,
// sensors, driver, estimator, controller, planner, path, duration_s, seed, scoring, criteria.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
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
};

// Goal mode: the scenario's "goal" instead of a "path": {"x": m, "y": m, "yaw": rad (optional,
// default 0)} in the world frame, or "world" for the goal the world defines (its "goal" site:
// generated corridor/clutter worlds and BARN). The planner {"type": "navigation", ...} drives.
struct GoalSpec {
  bool from_world = false;
  core::Pose2 pose;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  // file name, for messages
  sim::SimParams sim;
  core::Json estimator;   // {"type": ..., params} without the runner keys
  core::Json controller;  // {"type": ..., params} without the runner keys
  core::Json planner;
  ControllerTiming controller_timing;
  EstimatorTiming estimator_timing;
  planning::PathSpec path;
  std::optional<GoalSpec> goal;             // goal mode when set (then `path` is unused)
  planning::NavigatorParams navigation;     // planner.type "navigation"
  ScoringParams scoring;
  double duration_s = 60.0;
  std::int64_t seed = 1;
  std::vector<Criterion> criteria;
  slam::LocalizationSpec localization;  // "localization": {"type": "none" | "slam" | "amcl", ...}
  core::Json resolved;  // the effective configuration, written as config.json
};

// Reads a scenario file, applies `--set` overrides, validates everything (components are
// constructed once), and throws core::ConfigError naming the file and the key.
Scenario loadScenario(const std::string& file, const std::vector<std::string>& overrides = {});
Scenario parseScenario(const core::Json& object, const std::string& source);

// A suite: {"name": ..., "scenarios": [{"file": "../x.json", "set": {"duration_s": 5}}, ...]}.
// A suite may also hold a "grid" and "seeds" as a sweep file does (see batch/sweep.h): it is
// then a league of its scenarios, run with `carbench sweep SUITE` (every scenario x the grid's
// product x the seeds); `carbench run` refuses such a suite rather than ignore the grid.
struct SuiteEntry {
  std::string file;                    // resolved relative to the suite file
  std::vector<std::string> overrides;  // key=value, applied after the command line's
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
Suite loadSuite(const std::string& file);

}  // namespace carbench::scenario

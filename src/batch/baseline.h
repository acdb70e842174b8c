// Baselines: a suite run recorded for gating. A baseline folder is a suite folder (suite.json and
// one run folder per scenario with result.json and config.json; trajectory.csv is dropped unless
// asked for, to keep the repository small) plus DIR/baseline.json:
//   {"suite", "version", "created_from", "cases": {id: {"config_sha256", "version", "seed", "pass"}},
//    "overrides": [...], "seed": N}     (overrides and seed only when given)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/params.h"

namespace carbench::batch {

struct BaselineOptions {
  std::string suite_file;
  std::string out;                     // the baseline folder, e.g. results/baselines/smoke
  std::vector<std::string> overrides;  // --set, applied to every scenario before the suite's own
  std::int64_t seed = -1;              // -1: each scenario's own
  bool force = false;                  // replace an existing baseline folder
  bool keep_trajectories = false;
  bool allow_failing = false;          // record even when a case fails its criteria
};

struct BaselineSummary {
  std::string suite;
  std::size_t cases = 0;
  std::size_t failed = 0;  // cases whose criteria failed
  bool written = false;
};

// Throws core::ConfigError when `out` exists and `force` is not set, or when it exists but is
// not a baseline folder (then even --force does not delete it).
void checkBaselineTarget(const std::string& out, bool force);

// Turns the suite folder `dir` (written by a suite run) into a baseline folder in place: drops
// trajectory.csv unless `keep_trajectories`, writes baseline.json. Returns baseline.json.
core::Json recordBaseline(const std::string& dir, const BaselineOptions& options);

// Runs the suite like `carbench run SUITE` into a sibling temporary folder, records it, then
// replaces `out` (only now, so a failed or interrupted update never leaves half a baseline).
// Every scenario is validated before anything runs. When a case fails its criteria and
// `allow_failing` is not set, nothing is written (written = false). `log` gets one line per
// scenario.
BaselineSummary updateBaseline(const BaselineOptions& options,
                               const std::function<void(const std::string&)>& log = {});

}  // namespace carbench::batch

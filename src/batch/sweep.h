// Sweep files and their expansion into cases. A sweep names a base scenario (or a suite, whose
// every scenario is a base), fixed overrides, a grid of axis values, random draws and seeds:
//
//   {"name": "lag_x_lookahead", "description": "...",
//    "base": "../standard_track.json",            (or "suite": "../suites/smoke.json")
//    "set": {"controller.lookahead.mode": "gain"},
//    "grid": {"controller.lookahead_gain": [0.3, 0.5, 0.7],
//             "car.motor.tau_s": {"from": 0.04, "to": 0.2, "steps": 5}},
//    "random": {"seed": 7, "draws": 10,
//               "axes": {"sensors.imu.gyro_noise_std": {"uniform": [0.0005, 0.002]},
//                        "car.calibration.track_error_m": {"normal": [0.0, 0.001]}}},
//    "seeds": [1, 2, 3]}
//
// A suite file with "grid" and/or "seeds" (scenarios/suites/league.json) is also a sweep file:
// its scenarios are the bases, with the same grid and seeds semantics (no "set" or "random").
//
// Cases = every base x (the cartesian product of the grid + the random draws) x seeds. A case's
// id depends on its parameters only ("c" + 12 hex digits of the SHA-256 of the canonical JSON
// {"params", "scenario", "seed"}), so ids survive the sweep file growing or its axes being
// reordered. Loading a sweep validates every case's scenario; nothing is run.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/params.h"
#include "scenario/scenario.h"

namespace carbench::batch {

struct SweepCase {
  std::string id;
  std::string scenario;                      // the base scenario's name
  core::Json params = core::Json::object();  // axis key -> value (grid or random axes only)
  std::int64_t seed = 0;
  std::string base_file;                     // the scenario file the case starts from
  std::vector<std::string> overrides;        // key=value applied to base_file, in order
  std::string config_sha256;                 // of the validated scenario's resolved configuration
};

// The case's scenario, loaded again from base_file and overrides (cases keep no scenario, so a
// sweep of 10^5 cases stays small). Throws core::ConfigError if the result differs from what
// was validated (a scenario file edited since the sweep was loaded).
scenario::Scenario loadCaseScenario(const SweepCase& c);

struct Sweep {
  std::string name;
  std::string description;
  std::string file;       // the sweep file, for messages
  std::string base;       // "base" or "suite" as written in the sweep file
  std::string base_kind;  // "scenario" | "suite"
  std::vector<std::string> scenarios;  // names of the base scenarios
  // [{"key", "kind": "grid", "values": [...]} | {"key", "kind": "random", "distribution": {...}}]
  core::Json axes = core::Json::array();
  core::Json set = core::Json::object();  // fixed overrides (the file's "set", then the command line's)
  core::Json random = nullptr;            // {"seed", "draws"} of the random part, or null
  core::Json seeds = nullptr;             // the "seeds" list, or null: each base scenario's own seed
  std::vector<SweepCase> cases;            // sorted by id
  std::string sha256;  // of the expanded case list: version + every (id, seed, config_sha256)
};

// Reads, expands and validates a sweep file. `extra_overrides` (key=value, from the command
// line) apply after the file's "set". Throws core::ConfigError naming the file and the key.
Sweep loadSweep(const std::string& file, const std::vector<std::string>& extra_overrides = {});

// "c" + 12 hex digits of sha256 of {"params": params, "scenario": scenario, "seed": seed}.
std::string caseId(const std::string& scenario, const core::Json& params, std::int64_t seed);

// A deterministic 1/count of the cases: index % count == index_ in the list sorted by id.
struct Shard {
  int index = 0;
  int count = 1;
  std::string text() const;  // "K/N"
};
// Parses "K/N" with 0 <= K < N; throws core::ConfigError otherwise.
Shard parseShard(const std::string& text);
std::vector<SweepCase> shardCases(const std::vector<SweepCase>& sorted_cases, const std::optional<Shard>& shard);

}  // namespace carbench::batch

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
// reordered. Loading a sweep validates every case's scenario; nothing is run. A sweep holds at
// most kMaxSweepCases cases, counted before any is built.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/params.h"
#include "scenario/scenario.h"

namespace carbench::batch {

inline constexpr std::uint64_t kMaxSweepCases = 1'000'000;

// The keys of a sweep file as written (read with core::JsonReader; loadSweep expands them).

// A grid axis written as a range: `steps` values from `from` to `to`, evenly spaced.
struct GridRange {
  std::optional<double> from;
  std::optional<double> to;
  std::optional<std::int64_t> steps;

  template <class V>
  void visit(V& v) {
    v.num("from", from, {.unit = "", .doc = "first value of the range"});
    v.num("to", to, {.unit = "", .doc = "last value of the range"});
    v.integer("steps", steps, {.unit = "", .min = 0, .max = 100000, .doc = "number of values (1: from only)"});
  }
  void validate(const core::ParamCheck& check) const;
};
// A grid axis: a list of distinct values, or a range.
using GridAxis = std::variant<std::vector<core::Json>, GridRange>;
using Grid = std::map<std::string, GridAxis>;  // scenario key -> axis

// Seeds written as a range: every seed from `from` to `to`.
struct SeedRange {
  std::optional<std::int64_t> from;
  std::optional<std::int64_t> to;

  template <class V>
  void visit(V& v) {
    v.integer("from", from, {.unit = "", .min = 0, .max = INT64_MAX, .doc = "first seed"});
    v.integer("to", to, {.unit = "", .min = 0, .max = INT64_MAX, .doc = "last seed (at most from + 99999)"});
  }
  void validate(const core::ParamCheck& check) const;
};
// "seeds": absent (each base scenario's own seed), a list of distinct seeds, or a range.
using SeedSpec = std::variant<std::monostate, std::vector<std::int64_t>, SeedRange>;

// A random axis: exactly one distribution.
struct Distribution {
  std::vector<core::Json> uniform;
  std::vector<core::Json> log_uniform;
  std::vector<core::Json> normal;
  std::vector<core::Json> choice;

  template <class V>
  void visit(V& v) {
    v.list("uniform", uniform, {.min_size = 1, .doc = "[lo, hi]: uniform in lo .. hi"});
    v.list("log_uniform", log_uniform, {.min_size = 1, .doc = "[lo, hi]: log-uniform in lo .. hi, 0 < lo"});
    v.list("normal", normal, {.min_size = 1, .doc = "[mean, std]: normal"});
    v.list("choice", choice, {.min_size = 1, .doc = "[values]: one of the values, each equally likely"});
  }
  void validate(const core::ParamCheck& check) const;
  // The distribution given ("uniform", "log_uniform", "normal" or "choice") and its list.
  std::pair<std::string, const std::vector<core::Json>*> given() const;
};

// "random": `draws` cases, each axis drawn from its distribution by a stream seeded `seed`.
struct RandomSpec {
  std::int64_t seed = 1;
  std::optional<std::int64_t> draws;
  std::map<std::string, Distribution> axes;

  template <class V>
  void visit(V& v) {
    v.integer("seed", seed, {.unit = "", .min = 0, .max = INT64_MAX, .doc = "seed of the random draws (not of the runs)"});
    v.integer("draws", draws, {.unit = "", .min = 1, .max = 1000000, .doc = "number of random cases (required)"});
    v.map("axes", axes, {.item = "key", .doc = "scenario key -> distribution (required)"});
  }
  void validate(const core::ParamCheck& check) const;
};

// The grid and seeds: the keys a sweep file shares with a league (a suite with them).
struct SweepAxes {
  std::variant<std::monostate, Grid> grid;
  SeedSpec seeds;

  template <class V>
  void visit(V& v) {
    v.oneOf("grid", grid, "scenario key -> values: every combination of the axes' values is a case");
    v.oneOf("seeds", seeds, "every case runs with each seed; absent: each base scenario's own seed");
  }
  void validate(const core::ParamCheck& check) const;
};

struct SweepFile {
  std::optional<std::string> name;  // the file name without .json when absent
  std::string description;
  std::string base;   // a scenario file, relative to the sweep file
  std::string suite;  // or a suite file
  std::map<std::string, core::Json> set;
  SweepAxes axes;
  std::variant<std::monostate, RandomSpec> random;

  template <class V>
  void visit(V& v) {
    v.text("name", name, "sweep name: letters, digits, '_', '-', '.' (results go to results/sweeps/<name>/); the file name when absent");
    v.text("description", description, "what the sweep explores");
    v.text("base", base, "the base scenario file, relative to the sweep file (or give suite)");
    v.text("suite", suite, "a suite file: each of its scenarios is a base (or give base)");
    v.map("set", set, {.item = "key", .doc = "fixed overrides of scenario keys, applied to every case"});
    axes.visit(v);
    v.oneOf("random", random, "random axes, drawn after the grid's combinations");
  }
  void validate(const core::ParamCheck& check) const;
};

// Every key a sweep file can hold.
std::vector<core::ParamDoc> describeSweepKeys();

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

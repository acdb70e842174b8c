// Regression gating: compares the cases of a result folder (run, suite or sweep) with a baseline
// folder of the same suite or sweep, metric by metric, with per-metric tolerances, and checks
// each case's own pass/fail criteria. docs/gating.md is the user documentation.
//
// Tolerances: a metric may move by max(abs, rel * |baseline|) in its bad direction before it
// counts as regressed; moving further than that in its good direction is "improved".
//
// Gate file (strict; an unknown key or metric is an error naming the file and the key):
//   {"description": "...",
//    "metrics": {"lateral_rms_m": {"abs": 0.003, "rel": 0.1, "direction": "lower_is_better"}, ...},
//    "ignore": ["cmd_rate_rms_rad_s2", ...]}
// Each metric entry overrides only the fields it names; direction is one of lower_is_better,
// higher_is_better, two_sided (any change beyond the tolerance regresses), informational (not
// gated).
//
// gate.json (other tools read it; keep the names):
//   {"baseline": path, "current": path, "pass": bool, "warnings": [...],
//    "rows": [{"case", "metric", "baseline", "current", "delta", "tolerance", "verdict",
//              "group", "message"}]}
// verdict is "ok" | "regressed" | "improved" | "missing" | "criteria_failed". tolerance is
// {"abs", "rel", "direction", "limit"} (limit: the value current may reach before it regresses)
// or null on "criteria" and missing-case rows. baseline/current/delta are numbers or null.
// A case's criteria row has metric "criteria" (values 1 = pass, 0 = fail); a missing case has
// metric "*".
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "batch/results_folder.h"
#include "core/params.h"

namespace carbench::batch {

enum class Direction { kLowerIsBetter, kHigherIsBetter, kTwoSided, kInformational };

const char* directionName(Direction d);

struct Tolerance {
  double abs = 0.0;  // in the metric's unit
  double rel = 0.0;  // fraction of |baseline|
  Direction direction = Direction::kLowerIsBetter;

  // The change allowed against `baseline`: max(abs, rel * |baseline|).
  double allowed(double baseline) const;
};

struct GateConfig {
  std::map<std::string, Tolerance> metrics;  // every metric carbench knows, with its tolerance
  std::set<std::string> ignore;              // metrics not gated
  std::string source;                        // the gate file, or "" for the defaults
  // --strict-config: a case whose config_sha256 differs from the baseline's fails (a row with
  // metric "config_sha256", verdict regressed) instead of warning, so an edited scenario cannot
  // pass against a baseline recorded for the old one.
  bool strict_config = false;

  // True when `metric` is compared (known, not ignored, not informational).
  bool gated(const std::string& metric) const;
};

// The built-in tolerances for every metric in scenario::metricNames() (see docs/gating.md).
GateConfig defaultGateConfig();

// The defaults with a gate file's overrides applied. Throws core::ConfigError naming `source`
// and the key.
GateConfig parseGateConfig(const core::Json& object, const std::string& source);
GateConfig loadGateConfig(const std::string& file);

// Top-level result.json fields that are never gated (wall-clock figures and bookkeeping);
// accepted in a gate file's "ignore" list.
const std::set<std::string>& nonMetricFields();

enum class Verdict { kOk, kRegressed, kImproved, kMissing, kCriteriaFailed };

const char* verdictName(Verdict v);

struct GateRow {
  std::string group;    // suite / sweep / run name
  std::string case_id;
  std::string metric;   // a metric name, "criteria" or "*" (a missing case)
  std::optional<double> baseline;  // absent: not there; NaN: not a finite number
  std::optional<double> current;
  std::optional<Tolerance> tolerance;
  double limit = 0.0;  // with a tolerance: the value current may reach before it regresses
  Verdict verdict = Verdict::kOk;
  std::string message;  // for failures: expected vs actual

  std::optional<double> delta() const;  // current - baseline when both are finite
};

struct GateReport {
  std::string baseline_path;
  std::string current_path;
  std::string kind;  // "run" | "suite" | "sweep"
  std::string name;  // the suite's / sweep's / scenario's name
  std::string gate_file;
  std::vector<std::string> warnings;
  // The git commits the two sides were run at ("unknown" or "none" when not recorded; several
  // joined with ", "). Information, not a warning: every commit differs from its baseline's.
  std::string baseline_commit;
  std::string current_commit;
  std::vector<GateRow> rows;
  std::vector<std::string> missing_in_current;   // case ids only in the baseline
  std::vector<std::string> missing_in_baseline;  // case ids only in the current folder

  std::size_t count(Verdict v) const;
  // Nothing regressed, no criterion failed and nothing is missing.
  bool pass() const;
  // 0 pass, 1 a regression or failed criteria, 2 missing cases or metrics (bad input).
  int exitCode() const;
};

// Compares one metric; sets `limit` to the value current may reach before it regresses.
// Non-finite values: NaN current against a finite baseline regresses (unless informational).
Verdict compareMetric(double baseline, double current, const Tolerance& t, double* limit = nullptr);

// Gates `current` against `baseline`. Throws core::ConfigError when they are not comparable:
// different kinds or names (a baseline from another suite or sweep), duplicate case ids, a
// result without a metrics object.
GateReport gateResults(const ResultsFolder& current, const ResultsFolder& baseline, const GateConfig& config);

// Loads both folders (loadResultsFolder; a malformed file is a ConfigError naming it), checks
// BASELINE/baseline.json when there is one, and gates.
GateReport gateFolders(const std::string& current_dir, const std::string& baseline_dir, const GateConfig& config);

// Outputs.
core::Json gateJson(const GateReport& report);         // DIR/gate.json
// stdout: case, metric, baseline, current, delta, verdict; then the failure messages and a
// summary line. `brief`: only the rows that are not ok.
std::string gateTable(const GateReport& report, bool brief = false);
std::string gateMarkdown(const GateReport& report);    // a pull-request comment, regressions first

// A number for tables: 5 significant digits, "-" when absent, "nan" when not finite.
std::string formatValue(const std::optional<double>& v);

}  // namespace carbench::batch

// Automatic tuning: find the parameters that minimise an objective over one or more scenarios
// and seeds with a derivative-free optimiser (NLopt's Nelder-Mead, Subplex, BOBYQA or COBYLA),
// in the normalised box [0, 1]^n of the parameters' bounds.
//
// One evaluation of the objective runs every (scenario, seed) case of a candidate on the worker
// pool (parallelFor) and waits for all of them (batch-synchronous), then reduces the results in
// a fixed order, so the search path and the result do not depend on the number of workers. The
// default objective, to be minimised, is
//   mean(lateral_rms_m) + jitter_weight * mean(cmd_jitter_std_rad_s)
//     + failure_penalty * (failed criteria + failed runs) / cases
// (a failed run counts its missing metrics as failure_penalty each).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/params.h"

namespace carbench::batch {

// ---------------------------------------------------------------------------------------------
// The optimiser alone (also used by the tests on synthetic objectives).

struct MinimizeOptions {
  std::string algorithm = "neldermead";  // "neldermead" | "sbplx" | "bobyqa" | "cobyla"
  int budget = 40;                       // objective evaluations at most
  double initial_step = 0.25;            // first simplex / trust radius, as a fraction of each range
  double xtol_rel = 1e-6;                // stop when the normalised step is below this
};

struct MinimizeResult {
  std::vector<double> x;  // the best point found
  double f = 0.0;
  int evaluations = 0;
  std::string stop_reason;
};

// The algorithms of MinimizeOptions::algorithm.
const std::vector<std::string>& tuneAlgorithms();

// Minimises fn over the box [lo, hi] from x0 (clamped into it). fn is called once per distinct
// point, the start first, and at most options.budget times (a point the algorithm asks for again
// is answered from the points already evaluated). fn may throw: the search stops and the
// exception is rethrown. Deterministic.
MinimizeResult minimizeBounded(const std::vector<double>& lo, const std::vector<double>& hi, const std::vector<double>& x0,
                               const std::function<double(const std::vector<double>&)>& fn, const MinimizeOptions& options);

// ---------------------------------------------------------------------------------------------
// Tuning scenarios.

struct TuneParam {
  std::string key;     // a scenario key, as written with --set (controller.lookahead_gain)
  double lo = 0.0, hi = 1.0;
  double start = 0.0;  // the scenario's own value (clamped into [lo, hi])
  std::string unit;
  std::string bounds_from;  // "documented" | "given"
};

struct TuneEvaluation {
  int index = 0;
  core::Json params = core::Json::object();  // key -> value
  double objective = 0.0;
  double lateral_rms_m = 0.0;      // mean over the cases
  double cmd_jitter_std_rad_s = 0.0;
  int failed_criteria = 0;          // summed over the cases
  int failed_runs = 0;
};

struct TuneOptions {
  std::vector<std::string> scenarios;  // scenario or suite files (a suite adds each entry)
  std::vector<std::string> sets;       // fixed --set overrides for every case
  std::vector<std::string> params;     // "key" (documented bounds) or "key=lo:hi"
  std::vector<std::int64_t> seeds;     // empty: each scenario's own seed
  MinimizeOptions search;
  int jobs = 0;
  double jitter_weight = 0.02;   // m per rad/s
  double failure_penalty = 0.05; // m per failed criterion per case
  std::string out;               // the tuning folder
  // Called after each evaluation (in evaluation order), e.g. for a progress line.
  std::function<void(const TuneEvaluation&, int budget)> progress;
};

struct TuneReport {
  std::string out;
  std::vector<TuneParam> params;
  std::vector<std::string> case_names;  // "scenario seed N" for each case of an evaluation
  std::vector<TuneEvaluation> evaluations;  // in the order they ran; [0] is the start point
  std::size_t best = 0;                     // index into evaluations
  std::string stop_reason;
  int jobs = 0;
  double wall_s = 0.0;
  core::Json json() const;  // tune.json
};

// Resolves the parameters' bounds (documented min/max unless given; an unbounded key without a
// range is an error) and start values from the first scenario. Throws core::ConfigError naming
// the key.
std::vector<TuneParam> resolveTuneParams(const TuneOptions& options);

// Runs the search and writes OUT/tune.json (options, parameters, every evaluation, the best),
// OUT/evaluations.csv and OUT/best.json: a suite of the tuned scenarios with the best
// parameters as its "set" overrides and the tuned seeds (options.seeds) as its "seeds", so it
// reruns exactly what was tuned: `carbench run OUT/best.json`, or with seeds (a league)
// `carbench sweep OUT/best.json`; bestRerunCommand says which. Throws
// core::ConfigError on bad input before anything runs (or is written).
TuneReport runTune(const TuneOptions& options);

// The command that reruns OUT/best.json: carbench run, or carbench sweep when seeds were tuned.
std::string bestRerunCommand(const TuneOptions& options);

}  // namespace carbench::batch

// Running a sweep: every case (or a shard's share) on a pool of worker threads, each case
// an independent runScenario() (its own MuJoCo model and data), every finished case appended
// to DIR/cases.jsonl at once, so a killed sweep loses only the cases that were running and
// --resume continues it. Results do not depend on the number of workers.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "batch/results_folder.h"
#include "batch/sweep.h"

namespace carbench::batch {

enum class ProgressMode {
  kAuto,   // a bar updated in place on a terminal, plain lines (every ~10 s or 10%) otherwise
  kLines,  // plain lines
  kNone,
};

struct SweepRunOptions {
  std::string out;  // the sweep folder
  int jobs = 0;     // worker threads; 0: one per hardware thread
  std::optional<Shard> shard;
  bool resume = false;  // continue the sweep in `out`, skipping cases already in cases.jsonl
  ProgressMode progress = ProgressMode::kAuto;
};

struct SweepRunReport {
  std::string out;
  std::size_t total = 0;    // cases of this folder (the shard's share)
  std::size_t resumed = 0;  // already in cases.jsonl before this run
  std::size_t ran = 0;      // run now
  std::size_t failed = 0;   // recorded cases that did not pass (criteria or a failed run)
  std::size_t duplicates_dropped = 0;  // --resume: lines of cases.jsonl with an id seen before, removed
  int jobs = 0;
  double wall_s = 0.0;
  std::vector<CaseRecord> records;  // every recorded case, one per id, sorted by id
};

// Checks the output folder (see checkOutputFolder; with --resume also that it holds this
// sweep and shard), writes sweep.json, runs the cases, then writes summary.csv and sweep.json
// with the timing. Throws core::ConfigError before writing anything on bad input.
SweepRunReport runSweep(const Sweep& sweep, const SweepRunOptions& options);

}  // namespace carbench::batch

// Benchmark reports: runs the Google Benchmark programs (bench_sim, bench_scenario) with JSON
// output, merges them into one bench.json and renders bench.md and bench.html; optionally
// compares against an older bench.json with ratios (never absolute times, which depend on the
// machine).
//
// bench.json: {"carbench_version", "carbench_commit", "min_time_s", "programs": [{"name", "path", "context"}],
//              "benchmarks": [<Google Benchmark entry> + "program" (+ "ratio", "ratio_basis")],
//              "compare": {"against", "matched", "only_new": [...], "only_old": [...]}}   (with --compare)
// ratio: new/old items_per_second when both have it, otherwise old/new cpu_time; > 1 is faster.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/params.h"

namespace carbench::batch {

struct BenchOptions {
  std::string out = "results/bench";
  std::string compare;       // an older bench.json (or a plain Google Benchmark JSON file)
  double min_time_s = 0.05;  // --benchmark_min_time
  std::string filter;        // --benchmark_filter, empty: all
  std::string bench_dir;     // where bench_sim and bench_scenario are; empty: next to carbench
};

// The programs, in order: <carbench's folder>/../../bench/{bench_sim,bench_scenario}.
std::vector<std::string> benchPrograms(const std::string& bench_dir);
std::string defaultBenchDir();  // from /proc/self/exe

// Merges (program name, Google Benchmark JSON) pairs; throws core::ConfigError on a file that is
// not Google Benchmark output.
core::Json mergeBenchmarks(const std::vector<std::pair<std::string, core::Json>>& runs);

// Adds ratio / ratio_basis to every benchmark of `merged` that is also in `old`, and "compare".
void compareBenchmarks(core::Json& merged, const core::Json& old, const std::string& old_path);

// Benchmark entries that are not run statistics (name, times, items/s) are user counters.
std::vector<std::pair<std::string, double>> benchCounters(const core::Json& entry);

std::string benchMarkdown(const core::Json& merged);
std::string benchHtml(const core::Json& merged);

// The whole `carbench bench`: runs the programs, writes OUT/bench.json, bench.md, bench.html.
// Returns 0, or 1 when a program failed. Throws core::ConfigError on bad input (a missing
// program, an unreadable --compare file) before running anything.
int runBench(const BenchOptions& options, const std::function<void(const std::string&)>& log = {});

}  // namespace carbench::batch

// Joining the folders of a sharded sweep (carbench sweep --shard K/N) into one sweep folder:
// cases.jsonl concatenated and de-duplicated by id, summary.csv, sweep.json with "shard": null.
// A merge of all shards equals the unsharded sweep (apart from the wall-clock fields).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace carbench::batch {

struct MergeReport {
  std::string out;
  std::size_t inputs = 0;
  std::size_t sweep_total = 0;  // cases of the whole sweep
  std::size_t listed = 0;       // cases the inputs were meant to hold (their sweep.json "cases")
  std::size_t recorded = 0;     // cases with a result, one per id
  std::size_t duplicates = 0;   // identical lines for the same id that were dropped
  std::size_t failed = 0;       // recorded cases that did not pass
  std::vector<std::string> missing;         // listed ids without a result
  std::vector<std::string> missing_shards;  // "K/N" of shards not given
  bool complete() const { return recorded == sweep_total && missing.empty(); }
};

// Throws core::ConfigError (writing nothing) when `out` exists and is not empty, an input is not
// a sweep folder, the inputs are not of one sweep (sweep_sha256), or two inputs hold different
// results for the same case. Missing cases are reported, not an error. With `replace`, an `out`
// that holds an earlier merge and nothing else (sweep.json with "shard": null, cases.jsonl,
// summary.csv) is rewritten, so a merge can be run again after the missing shards ran.
MergeReport mergeSweepFolders(const std::vector<std::string>& dirs, const std::string& out, bool replace = false);

}  // namespace carbench::batch

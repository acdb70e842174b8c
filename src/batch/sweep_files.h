// The files of a sweep folder (see batch/results_folder.h for the format other tools read):
// sweep.json, cases.jsonl (one line per finished case, appended and synced as each case ends)
// and summary.csv.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "batch/results_folder.h"
#include "batch/sweep.h"
#include "core/params.h"

namespace carbench::batch {

// One line of cases.jsonl: {"id", "params", "seed", "scenario", "result"}.
core::Json caseLine(const std::string& id, const core::Json& params, std::int64_t seed, const std::string& scenario,
                    const core::Json& result);
core::Json caseLine(const CaseRecord& record);

// A case line (or a result object) without the wall-clock fields (result.wall_time_s,
// result.real_time_factor): what must be identical between two runs of the same case.
core::Json withoutWallClock(const core::Json& line_or_result);

// sweep.json: {"sweep", "description", "sweep_sha256", "base", "base_kind", "scenarios",
// "version", "axes": [{"key", "kind": "grid", "values"} | {"key", "kind": "random",
// "distribution"}], "set", "random": {"seed", "draws"} or null, "seeds" or null, "cases": [{"id",
// "params", "seed", "scenario"}] (this folder's, sorted by id), "total" (cases of this folder),
// "sweep_total" (cases of the whole sweep), "shard": "K/N" or null, "timing": null while running,
// then {"wall_s", "cases_per_minute", "jobs", "cases_run", "cases_resumed"}}.
core::Json sweepMeta(const Sweep& sweep, const std::vector<SweepCase>& cases, const std::optional<Shard>& shard,
                     const core::Json& timing);

// summary.csv: id, scenario, seed, one column per parameter, one per metric, status, pass;
// one row per case (the first line of each id), sorted by id.
std::string summaryCsv(const std::vector<CaseRecord>& records);

// The records with one entry per id (the first), sorted by id.
std::vector<CaseRecord> uniqueById(const std::vector<CaseRecord>& records);

// cases.jsonl opened for appending by one process (an exclusive advisory lock): a second sweep
// writing the same folder is refused. Lines are written whole and synced to disk.
class CasesFile {
 public:
  explicit CasesFile(const std::string& path);
  ~CasesFile();
  CasesFile(const CasesFile&) = delete;
  CasesFile& operator=(const CasesFile&) = delete;

  // Cuts a trailing partial line (a sweep killed mid-write) off the file.
  void dropPartialLine();
  // Appends `line` + '\n' and syncs. Thread-safe.
  void append(const std::string& line);
  // Replaces the whole file with `text` (a temporary file renamed over it, so a kill at any
  // moment leaves the old or the new file) and keeps writing, and holding the lock, on the new one.
  void replace(const std::string& text);

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

// Output folder rules: a folder that does not exist or is empty is used as is; an existing
// non-empty folder is an error (it is never overwritten) unless `resume` and it holds
// sweep.json. Throws core::ConfigError with what to do.
void checkOutputFolder(const std::string& dir, bool resume);

}  // namespace carbench::batch

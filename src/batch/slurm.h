// A sweep as a Slurm job array (carbench sweep --slurm, docs/sweeps.md): one array task per shard,
// each running `carbench sweep FILE --shard K/N --resume --out SHARDS/K`, and one merge job that
// depends on the whole array (afterany) and joins the shard folders into the sweep folder. Only
// the scripts and the parsing of sbatch's answers live here; app/slurm_submit.cc runs sbatch.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace carbench::batch {

struct SlurmJob {
  std::string carbench;                 // absolute path of the carbench the tasks run
  std::string sweep_file;               // absolute path of the sweep file
  std::vector<std::string> sets;        // --set KEY=VALUE of the sweep, passed on as given
  std::string name;                     // the sweep's name (job names NAME and NAME-merge)
  int shards = 1;                       // N: array tasks 0 .. N-1, shard K/N each
  int cpus_per_task = 1;                // --cpus-per-task; each task runs -j this many workers
  std::string time;                     // --time of each array task and of the merge ("" = none given)
  std::string partition;                // --partition ("" = the cluster's default)
  std::vector<std::string> sbatch_args; // more sbatch options, one #SBATCH line each ("--mem=2G")
  std::string shards_dir;               // absolute: shard K writes SHARDS/K
  std::string out;                      // absolute: the merged sweep folder
  std::string logs_dir;                 // absolute: NAME_<array id>_<task>.log, NAME-merge_<id>.log
};

// Throws core::ConfigError when an sbatch option is unusable in a script line (a newline, or an
// option carbench sets itself: --array, --output, --job-name, --dependency, --parsable).
void checkSlurmJob(const SlurmJob& job);

std::string slurmArrayScript(const SlurmJob& job);  // sweep_array.sh
std::string slurmMergeScript(const SlurmJob& job);  // merge.sh

// The job id in `sbatch --parsable`'s answer ("123" or "123;cluster"), or nullopt.
std::optional<std::string> parseSbatchJobId(const std::string& answer);

}  // namespace carbench::batch

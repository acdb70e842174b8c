// carbench sweep --slurm: a sweep submitted as a Slurm job array plus a dependent merge job
// (batch/slurm.h writes the scripts; this runs sbatch). docs/sweeps.md, "Slurm".
#pragma once

#include <string>
#include <vector>

namespace carbench::batch {
struct Sweep;
}  // namespace carbench::batch

namespace carbench::app {

struct SlurmOptions {
  bool enabled = false;                 // --slurm
  int shards = 0;                       // --shards N (0: one shard per 50 cases, at most the case count)
  int cpus_per_task = 1;                // --cpus-per-task
  std::string time;                     // --time (sbatch's format; "": the partition's default)
  std::string partition;                // --partition ("": the cluster's default)
  std::vector<std::string> sbatch_args; // --sbatch OPTION (repeatable)
  std::string logs;                     // --logs DIR (default: <shards folder>/logs)
  std::string shards_dir;               // --shards-dir DIR (default: <out>.shards)
  bool dry_run = false;                 // --dry-run
};

// Validates everything, writes SHARDS/sweep_array.sh and SHARDS/merge.sh, checks the array with
// `sbatch --test-only` (Slurm refusing a partition or time limit ends here, nothing submitted),
// then submits the array and the merge (afterany) and prints the job ids and how to watch and
// resubmit. `out` is the merged sweep folder; `resume` resubmits into an existing shards folder
// (each task continues its shard). Throws core::ConfigError (exit 2) with Slurm's own message
// when sbatch refuses; whatever it wrote is removed again.
int submitSweepToSlurm(const SlurmOptions& options, const batch::Sweep& sweep, const std::string& sweep_file,
                       const std::vector<std::string>& sets, const std::string& out, bool resume, bool quiet);

}  // namespace carbench::app

#include "batch/slurm.h"

#include <cctype>

#include <fmt/format.h>

#include "core/error.h"
#include "core/process.h"

namespace carbench::batch {
namespace {

using core::shellQuote;

// The #SBATCH lines common to both scripts: partition, time, the user's own options.
std::string commonOptions(const SlurmJob& job) {
  std::string s;
  if (!job.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", job.partition);
  if (!job.time.empty()) s += fmt::format("#SBATCH --time={}\n", job.time);
  for (const auto& a : job.sbatch_args) s += fmt::format("#SBATCH {}\n", a);
  return s;
}

bool startsWithOption(const std::string& arg, const std::string& option) {
  return arg == option || arg.rfind(option + "=", 0) == 0;
}

}  // namespace

void checkSlurmJob(const SlurmJob& job) {
  for (const auto& a : job.sbatch_args) {
    if (a.find_first_of("\n\r") != std::string::npos || a.empty() || a[0] != '-') {
      throw core::ConfigError(fmt::format("--sbatch '{}': an sbatch option (starting with '-', one line), e.g. --sbatch=--mem=2G", a));
    }
    for (const char* own : {"--array", "-a", "--output", "-o", "--error", "-e", "--job-name", "-J", "--dependency", "-d",
                            "--parsable", "--cpus-per-task", "-c", "--time", "-t", "--partition", "-p"}) {
      if (startsWithOption(a, own) || (own[1] != '-' && a.rfind(own, 0) == 0 && a.size() > 2)) {
        throw core::ConfigError(fmt::format(
            "--sbatch '{}': carbench sets {} itself (use --cpus-per-task, --time, --partition, --logs)", a, own));
      }
    }
  }
  if (job.logs_dir.find_first_of(" \t\n\r%") != std::string::npos) {
    throw core::ConfigError(fmt::format("--logs '{}': Slurm's --output takes no blanks or '%' in the folder", job.logs_dir));
  }
  for (const auto* v : {&job.partition, &job.time, &job.name}) {
    if (v->find_first_of("\n\r ") != std::string::npos) {
      throw core::ConfigError(fmt::format("'{}': a Slurm partition, time or job name has no blanks or newlines", *v));
    }
  }
}

std::string slurmArrayScript(const SlurmJob& job) {
  std::string sets;
  for (const auto& s : job.sets) sets += " --set " + shellQuote(s);
  return fmt::format(
      "#!/bin/bash\n"
      "# Written by carbench sweep --slurm: task K of this array runs shard K/{n} of sweep {name}.\n"
      "# Resubmit failed tasks K, L with: sbatch --array=K,L {self}\n"
      "#SBATCH --job-name={name}\n"
      "#SBATCH --array=0-{last}\n"
      "#SBATCH --cpus-per-task={cpus}\n"
      "{common}"
      "#SBATCH --requeue\n"
      "#SBATCH --output={logs}/%x_%A_%a.log\n"
      "set -u\n"
      "# The shard count is written here, not read from SLURM_ARRAY_TASK_COUNT: a resubmitted\n"
      "# --array=K has a count of 1. --resume: a requeued or resubmitted task continues its shard.\n"
      "{carbench} sweep {file}{sets} \\\n"
      "  --shard \"$SLURM_ARRAY_TASK_ID/{n}\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\" \\\n"
      "  --resume --out {shards}/\"$SLURM_ARRAY_TASK_ID\"\n"
      "code=$?\n"
      "# 1 = a case failed its criteria: the shard itself is complete.\n"
      "[ \"$code\" -le 1 ] || exit \"$code\"\n"
      "exit 0\n",
      fmt::arg("n", job.shards), fmt::arg("last", job.shards - 1), fmt::arg("name", job.name),
      fmt::arg("self", shellQuote(job.shards_dir + "/sweep_array.sh")), fmt::arg("cpus", job.cpus_per_task),
      fmt::arg("common", commonOptions(job)), fmt::arg("logs", job.logs_dir), fmt::arg("carbench", shellQuote(job.carbench)),
      fmt::arg("file", shellQuote(job.sweep_file)), fmt::arg("sets", sets), fmt::arg("shards", shellQuote(job.shards_dir)));
}

std::string slurmMergeScript(const SlurmJob& job) {
  return fmt::format(
      "#!/bin/bash\n"
      "# Written by carbench sweep --slurm: joins the {n} shard folders of sweep {name} into {out}.\n"
      "# Run again after resubmitting failed tasks: sbatch --dependency=afterany:JOB {self}\n"
      "#SBATCH --job-name={name}-merge\n"
      "#SBATCH --cpus-per-task=1\n"
      "{common}"
      "#SBATCH --output={logs}/%x_%j.log\n"
      "set -u\n"
      "dirs=()\n"
      "for k in $(seq 0 {last}); do\n"
      "  if [ -f {shards}/\"$k/sweep.json\" ]; then\n"
      "    dirs+=({shards}/\"$k\")\n"
      "  else\n"
      "    echo \"shard $k/{n}: no results in {shards}/$k (the task did not start, or ended before writing)\" >&2\n"
      "  fi\n"
      "done\n"
      "if [ ${{#dirs[@]}} -eq 0 ]; then\n"
      "  echo \"no shard of sweep {name} has results: nothing to merge\" >&2\n"
      "  exit 1\n"
      "fi\n"
      "# Exit 1 when a case or a shard is missing (listed above and by merge) or a case failed.\n"
      "exec {carbench} merge \"${{dirs[@]}}\" --out {out} --replace\n",
      fmt::arg("n", job.shards), fmt::arg("last", job.shards - 1), fmt::arg("name", job.name),
      fmt::arg("out", shellQuote(job.out)), fmt::arg("self", shellQuote(job.shards_dir + "/merge.sh")),
      fmt::arg("common", commonOptions(job)), fmt::arg("logs", job.logs_dir), fmt::arg("shards", shellQuote(job.shards_dir)),
      fmt::arg("carbench", shellQuote(job.carbench)));
}

std::optional<std::string> parseSbatchJobId(const std::string& answer) {
  std::string id;
  for (const char c : answer) {
    if (c == ';' || c == '\n' || c == '\r') break;
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    id += c;
  }
  if (id.empty()) return std::nullopt;
  return id;
}

}  // namespace carbench::batch

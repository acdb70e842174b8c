#include "app/slurm_submit.h"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "app/cli.h"
#include "batch/slurm.h"
#include "batch/sweep.h"
#include "core/error.h"
#include "core/files.h"
#include "core/process.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

std::string selfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw core::ConfigError("--slurm: cannot find the carbench program itself (/proc/self/exe)");
  return self.string();
}

batch::SlurmJob jobFor(const SlurmOptions& o, const batch::Sweep& sweep, const std::string& sweep_file,
                       const std::vector<std::string>& sets, const std::string& out) {
  const int cases = static_cast<int>(sweep.cases.size());
  batch::SlurmJob job;
  job.carbench = selfPath();
  job.sweep_file = absolute(sweep_file);
  job.sets = sets;
  job.name = sweep.name;
  job.shards = o.shards > 0 ? o.shards : std::clamp((cases + 49) / 50, 1, std::max(cases, 1));
  if (job.shards > cases) {
    throw core::ConfigError(fmt::format("--shards {}: the sweep has only {} cases (allowed 1..{})", job.shards, cases, cases));
  }
  job.cpus_per_task = o.cpus_per_task;
  job.time = o.time;
  job.partition = o.partition;
  job.sbatch_args = o.sbatch_args;
  job.out = absolute(out);
  job.shards_dir = absolute(o.shards_dir.empty() ? out + ".shards" : o.shards_dir);
  job.logs_dir = absolute(o.logs.empty() ? job.shards_dir + "/logs" : o.logs);
  batch::checkSlurmJob(job);
  return job;
}

// The shards folder must be new or empty (or, with --resume, an earlier submission); the merged
// folder must not hold anything yet unless --resume (the merge then replaces an earlier merge).
void checkFolders(const batch::SlurmJob& job, bool resume) {
  auto nonEmpty = [](const std::string& d) {
    std::error_code ec;
    return core::pathExists(d) && !(core::isFolder(d) && fs::is_empty(d, ec));
  };
  if (nonEmpty(job.shards_dir) && !resume) {
    throw core::ConfigError(fmt::format(
        "{}: already holds shards or scripts of an earlier submission; nothing was submitted. Add --resume to resubmit "
        "every task (each continues its shard), or choose another --out / --shards-dir",
        job.shards_dir));
  }
  if (resume && nonEmpty(job.shards_dir) && !core::isFile(job.shards_dir + "/sweep_array.sh")) {
    throw core::ConfigError(fmt::format("{}: --resume: not a shards folder of carbench sweep --slurm (no sweep_array.sh)",
                                        job.shards_dir));
  }
  if (nonEmpty(job.out) && !resume) {
    throw core::ConfigError(fmt::format("{}: exists and is not empty; nothing was submitted. Choose another --out", job.out));
  }
}

// sbatch ARGS; Slurm's refusal becomes a ConfigError with its own words.
std::string sbatch(const std::vector<std::string>& args, const std::string& what) {
  std::vector<std::string> argv{"sbatch"};
  argv.insert(argv.end(), args.begin(), args.end());
  const core::ProgramOutput r = core::runCaptured(argv);
  if (r.code == 127 && r.out.empty()) {
    throw core::ConfigError(fmt::format("--slurm: cannot run sbatch ({}); is this a Slurm login node? (SLURM_CONF, PATH)",
                                        r.err.empty() ? "not found on PATH" : r.err));
  }
  if (r.code != 0) {
    std::string msg = r.err.empty() ? r.out : r.err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    throw core::ConfigError(fmt::format("sbatch refused the {} (exit {}); nothing was submitted:\n{}", what, r.code, msg));
  }
  return r.out;
}

void printDryRun(const batch::SlurmJob& job, const std::string& array, const std::string& merge) {
  fmt::print("# {}/sweep_array.sh\n{}\n# {}/merge.sh\n{}\n", job.shards_dir, array, job.shards_dir, merge);
  fmt::print("# carbench sweep --slurm would run (nothing was written or submitted):\n");
  fmt::print("mkdir -p {} {}\n", core::shellQuote(job.shards_dir), core::shellQuote(job.logs_dir));
  fmt::print("jid=$(sbatch --parsable {}/sweep_array.sh)\n", core::shellQuote(job.shards_dir));
  fmt::print("sbatch --parsable --dependency=afterany:$jid {}/merge.sh\n", core::shellQuote(job.shards_dir));
}

void printSubmitted(const batch::SlurmJob& job, std::size_t cases, const std::string& array_id, const std::string& merge_id) {
  const std::string array_script = core::shellQuote(job.shards_dir + "/sweep_array.sh");
  const std::string merge_script = core::shellQuote(job.shards_dir + "/merge.sh");
  fmt::print("sweep {}: {} cases in {} shards submitted to Slurm\n", job.name, cases, job.shards);
  fmt::print("  array job {} (tasks 0-{}, {} CPU{} each): shard K -> {}/K, log {}/{}_{}_K.log\n", array_id, job.shards - 1,
             job.cpus_per_task, job.cpus_per_task == 1 ? "" : "s", job.shards_dir, job.logs_dir, job.name, array_id);
  fmt::print("  merge job {} (runs after every task ended, afterany): -> {}, log {}/{}-merge_{}.log\n", merge_id, job.out,
             job.logs_dir, job.name, merge_id);
  fmt::print("watch:    squeue -j {},{}\n", array_id, merge_id);
  fmt::print("resubmit: failed tasks K,L: jid=$(sbatch --parsable --array=K,L {}); then merge again:\n", array_script);
  fmt::print("          sbatch --dependency=afterany:$jid {}\n", merge_script);
}

}  // namespace

int submitSweepToSlurm(const SlurmOptions& o, const batch::Sweep& sweep, const std::string& sweep_file,
                       const std::vector<std::string>& sets, const std::string& out, bool resume, bool quiet) {
  const batch::SlurmJob job = jobFor(o, sweep, sweep_file, sets, out);
  checkFolders(job, resume);
  const std::string array = batch::slurmArrayScript(job);
  const std::string merge = batch::slurmMergeScript(job);
  if (o.dry_run) {
    printDryRun(job, array, merge);
    return 0;
  }
  OutFolder shards(job.shards_dir);
  OutFolder logs(job.logs_dir);
  const std::string array_path = job.shards_dir + "/sweep_array.sh";
  const std::string merge_path = job.shards_dir + "/merge.sh";
  core::writeFileAtomic(array_path, array);
  core::writeFileAtomic(merge_path, merge);
  fs::permissions(array_path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  fs::permissions(merge_path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);

  sbatch({"--test-only", array_path}, "array job");
  const std::string answer = sbatch({"--parsable", array_path}, "array job");
  const auto array_id = batch::parseSbatchJobId(answer);
  if (!array_id) throw core::ConfigError(fmt::format("sbatch --parsable answered '{}', not a job id", answer));
  std::string merge_id;
  try {
    merge_id = batch::parseSbatchJobId(sbatch({"--parsable", "--dependency=afterany:" + *array_id, merge_path}, "merge job"))
                   .value_or("");
    if (merge_id.empty()) throw core::ConfigError("sbatch --parsable did not answer a job id for the merge job");
  } catch (const core::ConfigError&) {
    core::runCaptured({"scancel", *array_id});  // the array without its merge would be half a submission
    throw;
  }
  shards.keep();
  logs.keep();
  if (!quiet) printSubmitted(job, sweep.cases.size(), *array_id, merge_id);
  return 0;
}

}  // namespace carbench::app

// carbench sweep / merge: parameter sweeps over scenarios on worker threads, sharded across
// machines, and the merge of the shards (src/batch/sweep*.h; docs/sweeps.md).
#include <algorithm>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "app/cli.h"
#include "app/slurm_submit.h"
#include "app/video_options.h"
#include "batch/sweep.h"
#include "batch/sweep_files.h"
#include "batch/sweep_merge.h"
#include "batch/sweep_run.h"
#include "core/error.h"
#include "scenario/results.h"

namespace carbench::app {
namespace {

using core::Json;

struct SweepOptions {
  std::string file;
  std::string out;
  int jobs = 0;
  std::string shard;
  bool resume = false;
  bool list = false;
  bool quiet = false;
  std::vector<std::string> sets;
  std::shared_ptr<VideoRequest> video;
  SlurmOptions slurm;
};

std::string valueText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return fmt::format("{:.6g}", v.get<double>());
  return v.dump();
}

std::string paramsText(const Json& params) {
  std::string s;
  for (const auto& [k, v] : params.items()) s += fmt::format("{}{}={}", s.empty() ? "" : " ", k, valueText(v));
  return s;
}

// A table of the recorded cases (short sweeps; summary.csv has everything).
void printTable(const std::vector<batch::CaseRecord>& records) {
  std::set<std::string> keys;
  std::set<std::string> scenarios;
  for (const auto& r : records) {
    for (const auto& [k, v] : r.params.items()) keys.insert(k);
    scenarios.insert(r.result.value("scenario", std::string()));
  }
  std::vector<std::string> header{"id"};
  if (scenarios.size() > 1) header.push_back("scenario");
  header.push_back("seed");
  header.insert(header.end(), keys.begin(), keys.end());
  const std::vector<std::string> metrics{"lateral_rms_m", "yaw_rms_rad", "cmd_jitter_std_rad_s"};
  header.insert(header.end(), metrics.begin(), metrics.end());
  header.push_back("pass");
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : records) {
    std::vector<std::string> row{r.id};
    if (scenarios.size() > 1) row.push_back(r.result.value("scenario", std::string()));
    row.push_back(std::to_string(r.seed));
    for (const auto& k : keys) row.push_back(r.params.contains(k) ? valueText(r.params[k]) : "");
    const Json m = r.result.value("metrics", Json::object());
    for (const auto& k : metrics) row.push_back(m.contains(k) ? fmt::format("{:.4f}", m[k].get<double>()) : "-");
    const bool ok = scenario::runStatusOf(r.result) == scenario::RunStatus::kOk;
    row.push_back(r.result.value("pass", false) ? "yes" : ok ? "NO" : "NO: " + r.result.value("reason", std::string()));
    rows.push_back(std::move(row));
  }
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], c + 1 == header.size() ? 0 : row[c].size());
  }
  auto print = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) line += fmt::format("{:<{}}  ", row[c], width[c]);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    fmt::print("{}\n", line);
  };
  print(header);
  for (const auto& row : rows) print(row);
}

void printFailures(const std::vector<batch::CaseRecord>& records) {
  std::size_t shown = 0;
  for (const auto& r : records) {
    if (r.result.value("pass", false)) continue;
    if (++shown > 10) {
      fmt::print("  ...\n");
      break;
    }
    std::string why = scenario::runStatusOf(r.result) == scenario::RunStatus::kOk ? std::string() : r.result.value("reason", std::string());
    if (why.empty()) {
      for (const auto& c : r.result.value("criteria", Json::array())) {
        if (!c.value("pass", true)) {
          why += fmt::format("{}{} {} {:g} (actual {:.4g})", why.empty() ? "" : ", ", c.value("metric", std::string()),
                             c.value("op", std::string()), c.value("expected", 0.0), c.value("actual", 0.0));
        }
      }
    }
    fmt::print("  FAIL {} ({} seed {}): {}\n", r.id, paramsText(r.params), r.seed, why);
  }
}

// --slurm with options that only a local run has.
void checkSlurmOptions(const SweepOptions& o) {
  if (!o.slurm.enabled) {
    if (o.slurm.dry_run) throw core::ConfigError("--dry-run: only with --slurm (--list shows the cases of a local sweep)");
    return;
  }
  if (!o.shard.empty()) throw core::ConfigError("--slurm runs every shard itself (--shards N); --shard is for one machine");
  if (o.jobs != 0) throw core::ConfigError("--slurm: each task runs --cpus-per-task workers; -j is for a local run");
  if (o.list) throw core::ConfigError("--slurm with --list: use --dry-run to see the scripts, --list alone for the cases");
  if (wantsVideo(*o.video)) throw core::ConfigError("--slurm: --video renders after a local run; render cases with carbench render");
}

int runSweepCommand(const SweepOptions& o) {
  checkSlurmOptions(o);
  const batch::Sweep sweep = batch::loadSweep(o.file, o.sets);
  if (o.slurm.enabled) {
    return submitSweepToSlurm(o.slurm, sweep, o.file, o.sets, o.out.empty() ? fmt::format("results/sweeps/{}", sweep.name) : o.out,
                              o.resume, o.quiet);
  }
  std::optional<batch::Shard> shard;
  if (!o.shard.empty()) shard = batch::parseShard(o.shard);
  if (o.list) {
    const auto cases = batch::shardCases(sweep.cases, shard);
    fmt::print("sweep {}: {} cases{} (sweep_sha256 {})\n", sweep.name, cases.size(),
               shard ? fmt::format(" in shard {} of {}", shard->text(), sweep.cases.size()) : "", sweep.sha256);
    for (const auto& c : cases) fmt::print("{}  {}  seed={}  {}\n", c.id, c.scenario, c.seed, paramsText(c.params));
    return 0;
  }
  checkVideoRequest(*o.video);
  batch::SweepRunOptions ro;
  ro.out = !o.out.empty() ? o.out
           : shard       ? fmt::format("results/sweeps/{}.shard-{}-of-{}", sweep.name, shard->index, shard->count)
                         : fmt::format("results/sweeps/{}", sweep.name);
  ro.jobs = o.jobs;
  ro.shard = shard;
  ro.resume = o.resume;
  ro.progress = o.quiet ? batch::ProgressMode::kNone : batch::ProgressMode::kAuto;
  const batch::SweepRunReport r = batch::runSweep(sweep, ro);
  if (r.duplicates_dropped > 0) {
    fmt::print(stderr, "sweep {}: cases.jsonl held {} duplicated line{} (a case id recorded twice); kept the first of each\n",
               sweep.name, r.duplicates_dropped, r.duplicates_dropped == 1 ? "" : "s");
  }
  if (!o.quiet) {
    if (r.records.size() <= 50) printTable(r.records);
    fmt::print("sweep {}{}: {} cases ({} run now{}), {} passed, {} failed; {:.1f} s on {} job{} ({:.1f} cases/min)\n",
               sweep.name, shard ? " shard " + shard->text() : "", r.total, r.ran,
               r.resumed > 0 ? fmt::format(", {} resumed", r.resumed) : "", r.records.size() - r.failed, r.failed,
               r.wall_s, r.jobs, r.jobs == 1 ? "" : "s", r.wall_s > 0 ? static_cast<double>(r.ran) * 60.0 / r.wall_s : 0.0);
    printFailures(r.records);
    fmt::print("results in {}/: cases.jsonl, summary.csv, sweep.json\n", r.out);
  }
  renderSweepVideos(*o.video, sweep, r, o.quiet);
  return r.failed == 0 ? 0 : 1;
}

void addSlurmOptions(CLI::App* cmd, SlurmOptions& s) {
  const std::string g = "Slurm (with --slurm)";
  cmd->add_flag("--slurm", s.enabled,
                "submit the sweep to Slurm as a job array of --shards tasks plus a merge job that runs after them "
                "(afterany) into --out; the shards go to <out>.shards/K")
      ->group(g);
  cmd->add_option("--shards", s.shards, "array tasks, one shard each (default: one per 50 cases)")->check(CLI::Range(1, 100000))->group(g);
  cmd->add_option("--cpus-per-task", s.cpus_per_task, "CPUs of each task, its -j (default 1)")->check(CLI::Range(1, 1024))->group(g);
  cmd->add_option("--time", s.time, "time limit of each task and of the merge, in sbatch's format (HH:MM:SS, D-HH); default: the partition's")
      ->group(g);
  cmd->add_option("--partition", s.partition, "partition (default: the cluster's default partition)")->group(g);
  cmd->add_option("--sbatch", s.sbatch_args, "another sbatch option for both jobs, e.g. --sbatch=--mem=2G (repeatable)")->group(g);
  cmd->add_option("--shards-dir", s.shards_dir, "folder of the shard folders and the two scripts (default: <out>.shards)")->group(g);
  cmd->add_option("--logs", s.logs, "folder of the job logs (default: <shards-dir>/logs)")->group(g);
  cmd->add_flag("--dry-run", s.dry_run, "print the two scripts and the sbatch commands; write and submit nothing")->group(g);
}

void addSweep(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand("sweep", "Run a parameter sweep (grid, random draws, seeds) over a scenario or suite");
  cmd->add_option("sweep", o->file, "sweep file (see scenarios/sweeps/ and docs/sweeps.md)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder (default: results/sweeps/<name>, or results/sweeps/<name>.shard-K-of-N)");
  cmd->add_option("-j,--jobs", o->jobs, "worker threads (default 0: one per hardware thread); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--shard", o->shard, "run only shard K of N (0 <= K < N): the cases whose index in the id-sorted list is K mod N");
  cmd->add_flag("--resume", o->resume, "continue the sweep in --out: skip the cases already in cases.jsonl (a missing or empty folder starts afresh)");
  cmd->add_option("--set", o->sets, "override a scenario key in every case, after the sweep's \"set\" (repeatable; changes the sweep's identity)");
  cmd->add_flag("--list", o->list, "print the cases (id, scenario, seed, parameters) and exit without running");
  cmd->add_flag("--quiet", o->quiet, "no progress and no table; the exit code tells all passed (0) / some failed (1) / bad input (2)");
  o->video = addVideoOptions(cmd, true);
  addSlurmOptions(cmd, o->slurm);
  cmd->footer(
      "Every case is validated before anything runs. Each finished case is appended to DIR/cases.jsonl\n"
      "at once, so a killed sweep loses only the cases that were running: run it again with --resume.\n"
      "An existing sweep folder is never overwritten (exit 2 without --resume). Writes DIR/sweep.json\n"
      "(the expanded cases, sweep_sha256, timing), DIR/cases.jsonl and DIR/summary.csv (one row per case,\n"
      "sorted by id). Exit code 0 when every case passes its criteria, 1 when one fails, 2 on bad input.\n"
      "Progress goes to stderr: a bar on a terminal, otherwise a line every ~10 s or 10% of the cases.\n"
      "\n"
      "Examples:\n"
      "  carbench sweep scenarios/sweeps/lag_x_lookahead.json                  # -> results/sweeps/lag_x_lookahead/\n"
      "  carbench sweep scenarios/sweeps/lag_x_lookahead.json -j 2 --out out/lag\n"
      "  carbench sweep scenarios/sweeps/lag_x_lookahead.json --out out/lag --resume   # after a kill\n"
      "  carbench sweep scenarios/sweeps/noise_x_estimator.json --list         # the cases, nothing run\n"
      "  carbench sweep scenarios/sweeps/delay_x_controller.json --set duration_s=20\n"
      "  # four machines (or a Slurm array, see docs/sweeps.md), then one merge:\n"
      "  parallel carbench sweep S.json --shard {}/4 -j 1 --out out/{} ::: 0 1 2 3\n"
      "  carbench merge out/0 out/1 out/2 out/3 --out out/all\n"
      "  # a Slurm job array of 8 shards and the merge after it (docs/sweeps.md, \"Slurm\"):\n"
      "  carbench sweep S.json --slurm --shards 8 --cpus-per-task 4 --time 01:00:00 --out /shared/out/S\n"
      "  carbench sweep S.json --slurm --shards 8 --dry-run              # the scripts, nothing submitted");
  commands().push_back({cmd, [o] { return runSweepCommand(*o); }});
}

void addMerge(CLI::App& app) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto replace = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("merge", "Join the shard folders of one sweep into one sweep folder");
  cmd->add_option("dirs", *dirs, "sweep folders (carbench sweep --shard K/N ... --out DIR)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", *out, "the merged sweep folder (must not exist, or be empty)")->required();
  cmd->add_flag("--quiet", *quiet, "print nothing but errors");
  cmd->add_flag("--replace", *replace,
                "rewrite an --out that holds an earlier merge and nothing else (merge again after missing shards ran)");
  cmd->footer(
      "cases.jsonl is concatenated and de-duplicated by id (sorted by id), summary.csv rebuilt, and\n"
      "sweep.json written with \"shard\": null; a merge of every shard equals the unsharded sweep.\n"
      "Refused (exit 2, nothing written): folders of different sweeps (sweep_sha256), a case with\n"
      "different results in two folders, an existing non-empty --out (unless --replace and it holds\n"
      "an earlier merge). Missing cases and shards are listed; the exit code is 1 when a case is\n"
      "missing or failed its criteria, 0 otherwise.\n"
      "\n"
      "Examples:\n"
      "  carbench merge out/0 out/1 out/2 out/3 --out out/all\n"
      "  carbench merge results/sweeps/lag_x_lookahead.shard-*-of-4 --out results/sweeps/lag_x_lookahead");
  commands().push_back({cmd, [dirs, out, quiet, replace] {
    const batch::MergeReport r = batch::mergeSweepFolders(*dirs, *out, *replace);
    if (!*quiet) {
      fmt::print("merged {} folders: {} of {} cases recorded ({} duplicate lines dropped), {} failed; results in {}/\n",
                 r.inputs, r.recorded, r.sweep_total, r.duplicates, r.failed, r.out);
    }
    if (!r.missing_shards.empty()) fmt::print(stderr, "missing shards: {}\n", fmt::join(r.missing_shards, ", "));
    if (!r.missing.empty()) {
      fmt::print(stderr, "{} cases have no result (run their shard again with --resume): {}{}\n", r.missing.size(),
                 fmt::join(r.missing.begin(), r.missing.begin() + static_cast<long>(std::min<std::size_t>(r.missing.size(), 20)), " "),
                 r.missing.size() > 20 ? " ..." : "");
    }
    if (r.recorded < r.sweep_total && r.missing.size() + r.recorded < r.sweep_total) {
      fmt::print(stderr, "{} cases of the sweep are in no given folder\n", r.sweep_total - r.recorded - r.missing.size());
    }
    return r.complete() && r.failed == 0 ? 0 : 1;
  }});
}

}  // namespace

void addSweepCommands(CLI::App& app) {
  addSweep(app);
  addMerge(app);
}

}  // namespace carbench::app

#include "batch/sweep_run.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include <fmt/format.h>

#include "batch/sweep_files.h"
#include "batch/worker_pool.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/results.h"
#include "scenario/runner.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;
using Clock = std::chrono::steady_clock;  // progress and timing only; never in a result

namespace {

std::string duration(double s) {
  if (s < 0) s = 0;
  const auto t = static_cast<long long>(s + 0.5);
  if (t < 60) return fmt::format("{}s", t);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
}

// Progress on stderr: a bar redrawn in place on a terminal, otherwise a plain line every ~10 s
// or every 10% of the cases. Workers only count; the waiting main thread prints.
class Progress {
 public:
  Progress(ProgressMode mode, std::string name, std::size_t total, std::size_t resumed, std::size_t resumed_failed,
           std::size_t to_run, int jobs)
      : name_(std::move(name)), total_(total), resumed_(resumed), resumed_failed_(resumed_failed), to_run_(to_run),
        start_(Clock::now()), last_line_(start_) {
    if (mode == ProgressMode::kAuto) mode = isatty(fileno(stderr)) != 0 ? ProgressMode::kAuto : ProgressMode::kLines;
    bar_ = mode == ProgressMode::kAuto;
    lines_ = mode == ProgressMode::kLines;
    if (lines_) {
      std::fprintf(stderr, "sweep %s: %zu cases to run on %d worker%s%s\n", name_.c_str(), to_run_, jobs, jobs == 1 ? "" : "s",
                   resumed_ > 0 ? fmt::format(" ({} of {} already done)", resumed_, total_).c_str() : "");
    }
  }

  void caseDone(bool pass) {
    if (!pass) ++failed_;
    ++done_;
  }

  void tick() {
    const std::size_t done = done_.load();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (bar_) {
      std::fprintf(stderr, "\r%s\033[K", status(done, elapsed, true).c_str());
      std::fflush(stderr);
    } else if (lines_ && done < to_run_) {
      const bool decile = to_run_ > 0 && done * 10 / to_run_ > last_decile_;
      const double since = std::chrono::duration<double>(Clock::now() - last_line_).count();
      if (decile || since >= 10.0) {
        last_decile_ = to_run_ > 0 ? done * 10 / to_run_ : 0;
        last_line_ = Clock::now();
        std::fprintf(stderr, "%s\n", status(done, elapsed, false).c_str());
      }
    }
  }

  void finish() {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (bar_) std::fprintf(stderr, "\r\033[K");
    if (lines_) std::fprintf(stderr, "%s\n", status(done_.load(), elapsed, false).c_str());
    std::fflush(stderr);
  }

 private:
  std::string status(std::size_t done, double elapsed, bool bar) const {
    const std::size_t all_done = resumed_ + done;
    const std::size_t failed = resumed_failed_ + failed_.load();
    std::string eta = "ETA ?";
    if (done >= to_run_) eta = "done";
    else if (done > 0) eta = "ETA " + duration(elapsed / static_cast<double>(done) * static_cast<double>(to_run_ - done));
    std::string text = fmt::format("{}/{} cases, {} failed, {} elapsed, {}", all_done, total_, failed, duration(elapsed), eta);
    if (!bar) return fmt::format("sweep {}: {}", name_, text);
    constexpr int kWidth = 24;
    const int filled = total_ > 0 ? static_cast<int>(kWidth * all_done / total_) : kWidth;
    return fmt::format("{} [{}{}] {}", name_, std::string(static_cast<std::size_t>(filled), '#'),
                       std::string(static_cast<std::size_t>(kWidth - filled), '.'), text);
  }

  std::string name_;
  std::size_t total_, resumed_, resumed_failed_, to_run_;
  bool bar_ = false, lines_ = false;
  std::atomic<std::size_t> done_{0}, failed_{0};
  Clock::time_point start_, last_line_;
  std::size_t last_decile_ = 0;
};

// The case's result.json object. A scenario file edited since the sweep was validated throws
// (the sweep stops: it is no longer the sweep its sweep_sha256 names).
Json runCase(const SweepCase& c) {
  const scenario::Scenario s = loadCaseScenario(c);
  scenario::RunResult r;
  try {
    r = scenario::runScenario(s, c.seed);
  } catch (const std::exception& e) {
    // The runner turns what goes wrong in a run into a failed run; anything else is recorded
    // the same way so one bad case never stops the sweep.
    r = scenario::RunResult{};
    r.scenario = s.name;
    r.seed = c.seed;
    r.status = scenario::RunStatus::kFailed;
    r.reason = fmt::format("exception: {}", e.what());
    r.criteria = scenario::evaluateCriteria(s.criteria, {}, false);
    r.pass = false;
  }
  return scenario::resultJson(s, r);
}

bool passed(const CaseRecord& r) { return r.result.is_object() && r.result.value("pass", false); }

// With --resume: the folder must hold this very sweep and shard.
void checkResumable(const fs::path& dir, const Sweep& sweep, const std::string& out, const std::string& shard_text) {
  const Json meta = core::loadJsonFile((dir / "sweep.json").string());
  const std::string sha = meta.value("sweep_sha256", std::string());
  if (sha != sweep.sha256) {
    throw core::ConfigError(fmt::format(
        "{}: --resume: the folder holds a different sweep ({} with sweep_sha256 {}; this is {} with {}): the sweep "
        "file, its scenarios or carbench's version changed. Nothing was changed; choose another --out",
        out, meta.value("sweep", std::string("?")), sha.substr(0, 12), sweep.name, sweep.sha256.substr(0, 12)));
  }
  const Json shard_json = meta.value("shard", Json());
  const std::string folder_shard = shard_json.is_string() ? shard_json.get<std::string>() : std::string();
  if (folder_shard != shard_text) {
    throw core::ConfigError(fmt::format("{}: --resume: the folder holds shard {} of the sweep, not {}; nothing was changed",
                                        out, folder_shard.empty() ? "(none: the whole sweep)" : folder_shard,
                                        shard_text.empty() ? "the whole sweep" : shard_text));
  }
}

// The cases a resumed folder already holds.
struct Resumed {
  std::set<std::string> ids;
  std::size_t failed = 0;
};

Resumed resumedCases(const std::string& cases_path, const std::vector<SweepCase>& cases, const std::string& sweep_name,
                     const std::string& shard_text) {
  std::set<std::string> wanted;
  for (const auto& c : cases) wanted.insert(c.id);
  Resumed out;
  for (const auto& r : uniqueById(readCasesJsonl(cases_path, sweep_name))) {
    if (!wanted.count(r.id)) {
      throw core::ConfigError(fmt::format("{}: case {} is not part of this sweep{}; nothing was changed", cases_path, r.id,
                                          shard_text.empty() ? "" : " shard " + shard_text));
    }
    out.ids.insert(r.id);
    if (!passed(r)) ++out.failed;
  }
  return out;
}

// A case recorded twice in cases.jsonl (two sweeps that ran one case, a file edited by hand) is
// kept once, the first line of its id, so that the folder stays one record per case for merge
// and gate. Returns how many lines were dropped.
std::size_t dropDuplicateLines(CasesFile& writer, const std::string& cases_path, const std::string& sweep_name) {
  const auto records = readCasesJsonl(cases_path, sweep_name);
  const auto unique = uniqueById(records);
  if (unique.size() == records.size()) return 0;
  std::string text;
  for (const auto& r : unique) text += caseLine(r).dump() + "\n";
  writer.replace(text);
  return records.size() - unique.size();
}

// Runs the pending cases on `jobs` workers, each appended to `writer` when it finishes.
void runPending(const std::vector<const SweepCase*>& pending, int jobs, CasesFile& writer, Progress& progress,
                ProgressMode mode) {
  parallelFor(
      pending.size(), jobs,
      [&](std::size_t i) {
        const SweepCase& c = *pending[i];
        const Json result = runCase(c);
        writer.append(caseLine(c.id, c.params, c.seed, c.scenario, result).dump());
        progress.caseDone(result.value("pass", false));
      },
      [&] { progress.tick(); }, std::chrono::milliseconds(mode == ProgressMode::kNone ? 1000 : 250));
  progress.finish();
}

}  // namespace

SweepRunReport runSweep(const Sweep& sweep, const SweepRunOptions& o) {
  if (o.out.empty()) throw core::ConfigError("sweep: no output folder");
  const std::vector<SweepCase> cases = shardCases(sweep.cases, o.shard);
  const std::string shard_text = o.shard ? o.shard->text() : std::string();
  if (cases.empty()) {
    throw core::ConfigError(fmt::format("{}: shard {} of {} cases is empty; use fewer shards", sweep.file, shard_text,
                                        sweep.cases.size()));
  }
  const fs::path dir(o.out);
  checkOutputFolder(o.out, o.resume);
  const bool continuing = core::isFile(dir / "sweep.json");
  if (continuing) checkResumable(dir, sweep, o.out, shard_text);

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!core::isFolder(dir)) throw core::ConfigError(fmt::format("{}: cannot create the output folder", o.out));
  // sweep.json first (a folder killed at any point afterwards is recognisable and resumable),
  // then cases.jsonl, whose lock keeps a second sweep out of this folder.
  const std::string meta_path = (dir / "sweep.json").string();
  if (!continuing) scenario::writeFileAtomic(meta_path, sweepMeta(sweep, cases, o.shard, nullptr).dump(2) + "\n");
  const std::string cases_path = (dir / "cases.jsonl").string();
  CasesFile writer(cases_path);
  Resumed have;
  std::size_t duplicates_dropped = 0;
  if (continuing) {
    have = resumedCases(cases_path, cases, sweep.name, shard_text);
    writer.dropPartialLine();
    duplicates_dropped = dropDuplicateLines(writer, cases_path, sweep.name);
  }
  std::vector<const SweepCase*> pending;
  for (const auto& c : cases) {
    if (!have.ids.count(c.id)) pending.push_back(&c);
  }

  const int jobs = workerCount(o.jobs, pending.size());
  const auto start = Clock::now();
  Progress progress(o.progress, sweep.name, cases.size(), have.ids.size(), have.failed, pending.size(), jobs);
  runPending(pending, jobs, writer, progress, o.progress);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();

  SweepRunReport report;
  report.out = o.out;
  report.total = cases.size();
  report.resumed = have.ids.size();
  report.ran = pending.size();
  report.duplicates_dropped = duplicates_dropped;
  report.jobs = jobs;
  report.wall_s = wall;
  report.records = uniqueById(readCasesJsonl(cases_path, sweep.name));
  for (const auto& r : report.records) report.failed += passed(r) ? 0 : 1;

  scenario::writeFileAtomic((dir / "summary.csv").string(), summaryCsv(report.records));
  const Json timing{{"wall_s", wall},
                    {"cases_per_minute", wall > 0 ? static_cast<double>(pending.size()) * 60.0 / wall : 0.0},
                    {"jobs", jobs},
                    {"cases_run", pending.size()},
                    {"cases_resumed", have.ids.size()}};
  scenario::writeFileAtomic(meta_path, sweepMeta(sweep, cases, o.shard, timing).dump(2) + "\n");
  return report;
}

}  // namespace carbench::batch

// carbench tune: derivative-free search for the parameters that minimise lateral RMS (with
// penalties on jitter and failed criteria) over scenarios and seeds (src/batch/tune.h).
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "app/cli.h"
#include "batch/tune.h"
#include "core/error.h"
#include "report/report.h"
#include "scenario/scenario.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;

struct TuneCliOptions {
  std::vector<std::string> scenarios;
  std::string params;
  std::string seeds;
  std::vector<std::string> sets;
  std::string out;
  std::string algorithm = "neldermead";
  int budget = 30;
  int jobs = 0;
  double jitter_weight = 0.02;
  double failure_penalty = 0.05;
  bool quiet = false;
};

int runTuneCommand(const TuneCliOptions& o) {
  batch::TuneOptions t;
  t.scenarios = o.scenarios;
  t.sets = o.sets;
  t.params = splitList(o.params, "--params");
  for (const auto& s : splitList(o.seeds, "--seeds")) {
    try {
      std::size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size() || v < 0) throw std::invalid_argument(s);
      t.seeds.push_back(v);
    } catch (const std::exception&) {
      throw core::ConfigError(fmt::format("--seeds {}: '{}' is not a seed (an integer >= 0)", o.seeds, s));
    }
  }
  t.search.algorithm = o.algorithm;
  t.search.budget = o.budget;
  t.jobs = o.jobs;
  t.jitter_weight = o.jitter_weight;
  t.failure_penalty = o.failure_penalty;
  const std::string first = fs::path(o.scenarios.front()).stem().string();
  t.out = o.out.empty() ? fmt::format("results/tune/{}", first) : o.out;
  if (!o.quiet) {
    // One line per evaluation on stderr: a search of minutes is never silent.
    t.progress = [](const batch::TuneEvaluation& e, int budget) {
      fmt::print(stderr, "tune: evaluation {} / {}: objective {:.6g}  lateral_rms_m {:.5f}\n", e.index + 1, budget, e.objective,
                 e.lateral_rms_m);
    };
  }
  const batch::TuneReport r = batch::runTune(t);
  report::ReportOptions ro;
  report::Report page;
  const auto files = report::writeReport(r.out, ro, &page);
  if (!o.quiet) {
    const auto& b = r.evaluations[r.best];
    const auto& s = r.evaluations[0];
    fmt::print("tune: {} evaluations x {} cases on {} job{} in {:.1f} s ({})\n", r.evaluations.size(), r.case_names.size(), r.jobs,
               r.jobs == 1 ? "" : "s", r.wall_s, r.stop_reason);
    fmt::print("  start: objective {:.6g}  lateral_rms_m {:.5f}  cmd_jitter_std_rad_s {:.4f}  failed criteria {}\n", s.objective,
               s.lateral_rms_m, s.cmd_jitter_std_rad_s, s.failed_criteria + s.failed_runs);
    fmt::print("  best:  objective {:.6g}  lateral_rms_m {:.5f}  cmd_jitter_std_rad_s {:.4f}  failed criteria {} (evaluation {})\n",
               b.objective, b.lateral_rms_m, b.cmd_jitter_std_rad_s, b.failed_criteria + b.failed_runs, b.index);
    std::string sets;
    for (const auto& p : r.params) sets += fmt::format(" --set {}={:.6g}", p.key, b.params[p.key].get<double>());
    fmt::print("  best parameters:{}\n", sets);
    fmt::print("results in {}/: tune.json, evaluations.csv, best.json ({}), {}, {}\n", r.out, batch::bestRerunCommand(t),
               fs::path(files.html).filename().string(), fs::path(files.markdown).filename().string());
  }
  return 0;
}

}  // namespace

void addTuneCommands(CLI::App& app) {
  auto o = std::make_shared<TuneCliOptions>();
  auto* cmd = app.add_subcommand("tune", "Find the parameters that minimise lateral RMS (+ jitter and failure penalties) over scenarios and seeds");
  cmd->add_option("scenario", o->scenarios, "scenario or suite files: every case counts in the objective")->required()->check(CLI::ExistingFile);
  cmd->add_option("--params", o->params, "parameters to tune, comma-separated: KEY (bounds: its documented range) or KEY=LO:HI")->required();
  cmd->add_option("--budget", o->budget, "objective evaluations at most (the start point is the first)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("-j,--jobs", o->jobs, "worker threads for the cases of one evaluation (0: one per hardware thread); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--seeds", o->seeds, "seeds of every scenario, comma-separated (default: each scenario's own seed)");
  cmd->add_option("--set", o->sets, "fixed override for every case (repeatable)");
  cmd->add_option("--out", o->out, "the tuning folder (default results/tune/<first scenario>); must not hold a tuning already");
  cmd->add_option("--algorithm", o->algorithm, "NLopt derivative-free optimiser")
      ->check(CLI::IsMember(batch::tuneAlgorithms()))
      ->capture_default_str();
  cmd->add_option("--jitter-weight", o->jitter_weight, "objective weight of the mean cmd_jitter_std_rad_s (m per rad/s)")->capture_default_str();
  cmd->add_option("--failure-penalty", o->failure_penalty, "objective penalty per failed criterion or failed run, per case (m)")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "print nothing; exit code 0 done, 2 bad input");
  cmd->footer(
      "Objective (minimised): mean lateral_rms_m + jitter_weight * mean cmd_jitter_std_rad_s\n"
      "  + failure_penalty * (failed criteria + failed runs) / cases, over every (scenario, seed) case.\n"
      "The search runs in the unit box of the bounds; each evaluation runs its cases on the workers and\n"
      "waits for all (batch-synchronous), so -j changes the speed, never the result.\n"
      "Writes DIR/tune.json, DIR/evaluations.csv, DIR/best.json (a suite: the scenarios with the best\n"
      "parameters as \"set\" overrides, and the --seeds when given) and DIR/report.html + report.md.\n"
      "Rerun best.json with `carbench run DIR/best.json`, or `carbench sweep DIR/best.json` when it\n"
      "has seeds (the end of the output prints the command). Progress: one line per evaluation (stderr).\n"
      "Examples:\n"
      "  carbench tune scenarios/standard_track.json --params controller.lookahead_gain,controller.delay_s --set controller.lookahead.mode=gain\n"
      "  carbench tune scenarios/standard_track.json --set controller.type=mpc --params controller.lateral_weight=1000:100000 --seeds 1,2,3 -j 2\n"
      "  carbench sweep results/tune/standard_track/best.json   (the second example: it tuned seeds 1,2,3)");
  commands().push_back({cmd, [o] { return runTuneCommand(*o); }});
}

}  // namespace carbench::app

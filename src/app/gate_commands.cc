// carbench gate / baseline update / bench: regression gating against a committed baseline, and
// benchmark reports. The work is in batch/gate, batch/junit, batch/baseline, batch/bench_report.
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "app/cli.h"
#include "batch/baseline.h"
#include "batch/bench_report.h"
#include "batch/gate.h"
#include "batch/junit.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/results.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;

struct GateOptions {
  std::string current;
  std::string baseline;
  std::string gate_file;
  std::string junit;
  std::string markdown;
  std::string out;
  bool brief = false;
  bool quiet = false;
  bool force = false;
  bool strict_config = false;
};

int runGate(const GateOptions& o) {
  std::string junit = o.junit, markdown = o.markdown;
  if (!o.out.empty()) {
    checkOutFolderFree(o.out, {"gate.json"}, o.force);
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (!core::isFolder(o.out)) throw core::ConfigError(fmt::format("{}: cannot create the output folder", o.out));
    if (junit.empty()) junit = (fs::path(o.out) / "junit.xml").string();
    if (markdown.empty()) markdown = (fs::path(o.out) / "gate.md").string();
  }
  if (!junit.empty()) prepareOutputFile(junit);
  if (!markdown.empty()) prepareOutputFile(markdown);
  batch::GateConfig config = o.gate_file.empty() ? batch::defaultGateConfig() : batch::loadGateConfig(o.gate_file);
  config.strict_config = o.strict_config;
  const batch::GateReport report = batch::gateFolders(o.current, o.baseline, config);

  if (!junit.empty()) scenario::writeFileAtomic(junit, batch::junitXml(report));
  if (!markdown.empty()) scenario::writeFileAtomic(markdown, batch::gateMarkdown(report));
  if (!o.out.empty()) {
    scenario::writeFileAtomic((fs::path(o.out) / "gate.json").string(), batch::gateJson(report).dump(2) + "\n");
  }
  for (const auto& w : report.warnings) fmt::print(stderr, "warning: {}\n", w);
  if (!o.quiet) {
    fmt::print("{}", batch::gateTable(report, o.brief));
  }
  if (report.exitCode() == 2) {
    fmt::print(stderr, "carbench: error: the comparison is incomplete (missing cases or metrics); see above\n");
  }
  return report.exitCode();
}

void addGate(CLI::App& app) {
  auto o = std::make_shared<GateOptions>();
  auto* cmd = app.add_subcommand("gate", "Compare results with a baseline metric by metric; fail on regressions");
  cmd->add_option("current", o->current, "run, suite or sweep folder to check")->required();
  cmd->add_option("--baseline", o->baseline, "baseline folder of the same suite/sweep (e.g. results/baselines/smoke)")->required();
  cmd->add_option("--gate", o->gate_file, "gate file with per-metric tolerances and ignored metrics (JSON)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--junit", o->junit, "write JUnit XML here (Jenkins, GitLab, GitHub Actions reporters)");
  cmd->add_option("--markdown", o->markdown, "write a Markdown summary here (a pull-request comment)");
  cmd->add_option("--out", o->out, "write DIR/gate.json (and DIR/junit.xml, DIR/gate.md unless given)");
  cmd->add_flag("--force", o->force, "write into an --out folder that holds other files (refused otherwise; one with gate.json is rewritten)");
  cmd->add_flag("--brief", o->brief, "print only the rows that are not ok");
  cmd->add_flag("--strict-config", o->strict_config,
                "a case whose scenario changed (config_sha256 differs from the baseline's) fails instead of warning");
  cmd->add_flag("--quiet", o->quiet, "print no table (warnings and errors still go to stderr)");
  cmd->footer(
      "Each case of CURRENT (by id) is compared with the same case of the baseline. A metric\n"
      "regresses when it moves in its bad direction by more than max(abs, rel * |baseline|),\n"
      "e.g. lateral_rms_m by more than max(0.002 m, 10%); completed regresses when it drops,\n"
      "collisions when they rise. A case whose own criteria fail (pass=false) fails the gate.\n"
      "Wall-clock figures (wall_time_s, real_time_factor) are never compared. A changed\n"
      "config_sha256 or version is a warning: the scenario itself changed.\n"
      "Gate file: {\"metrics\": {\"lateral_rms_m\": {\"abs\": 0.003, \"rel\": 0.1,\n"
      "  \"direction\": \"lower_is_better\"}}, \"ignore\": [\"cmd_rate_rms_rad_s2\"]}\n"
      "Exit codes: 0 nothing regressed, 1 a regression or failed criteria, 2 bad input: a\n"
      "malformed folder or gate file, a baseline of another suite, cases missing on either side.\n"
      "Details: docs/gating.md.\n"
      "Examples:\n"
      "  carbench run scenarios/suites/smoke.json --out results/smoke --quiet\n"
      "  carbench gate results/smoke --baseline results/baselines/smoke\n"
      "  carbench gate results/smoke --baseline results/baselines/smoke --junit junit.xml --markdown gate.md\n"
      "  carbench gate results/sweep_lag --baseline results/baselines/sweep_lag --gate gate.json --out results/gate");
  commands().push_back({cmd, [o] { return runGate(*o); }});
}

void addBaseline(CLI::App& app) {
  auto o = std::make_shared<batch::BaselineOptions>();
  auto quiet = std::make_shared<bool>(false);
  auto* group = app.add_subcommand("baseline", "Record baselines for `carbench gate`");
  group->require_subcommand(1);
  group->footer(
      "Examples:\n"
      "  carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke\n"
      "  carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke --force");
  auto* cmd = group->add_subcommand("update", "Run a suite and record it as a baseline folder");
  cmd->add_option("suite", o->suite_file, "suite JSON file (see scenarios/suites/)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "baseline folder, e.g. results/baselines/NAME")->required();
  cmd->add_flag("--force", o->force, "replace an existing baseline folder");
  cmd->add_option("--set", o->overrides, "override a key of every scenario (repeatable; recorded in baseline.json)");
  cmd->add_option("--seed", o->seed, "seed of every scenario (default: each scenario's own)")
      ->check(CLI::Range(INT64_C(0), INT64_MAX));
  cmd->add_flag("--keep-trajectories", o->keep_trajectories, "keep trajectory.csv (dropped by default: small repository)");
  cmd->add_flag("--allow-failing", o->allow_failing, "record even when a case fails its own criteria");
  cmd->add_flag("--quiet", *quiet, "print nothing");
  cmd->footer(
      "Writes a suite folder (suite.json, DIR/<scenario>/result.json and config.json) plus\n"
      "DIR/baseline.json {\"suite\", \"version\", \"created_from\", \"cases\": {id: {\"config_sha256\",\n"
      "\"version\"}}}. Refuses to overwrite an existing baseline without --force, and refuses to\n"
      "record a suite whose cases fail their criteria (exit 1) without --allow-failing. The folder is\n"
      "built beside DIR and moved into place at the end, so a failed update leaves the old baseline.\n"
      "Commit the folder; `carbench gate` compares later runs with it.\n"
      "Examples:\n"
      "  carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke\n"
      "  carbench baseline update scenarios/suites/standard.json --out results/baselines/standard --force");
  commands().push_back({cmd, [o, quiet] {
    std::function<void(const std::string&)> log;
    if (!*quiet) log = [](const std::string& line) { fmt::print("{}\n", line); };
    const auto s = batch::updateBaseline(*o, log);
    if (!s.written) {
      fmt::print(stderr, "carbench: {} of {} cases of suite {} fail their criteria; baseline not written "
                         "(--allow-failing records it anyway)\n", s.failed, s.cases, s.suite);
      return 1;
    }
    if (!*quiet) fmt::print("baseline of suite {} ({} cases) in {}\n", s.suite, s.cases, o->out);
    return 0;
  }});
}

void addBench(CLI::App& app) {
  auto o = std::make_shared<batch::BenchOptions>();
  auto* cmd = app.add_subcommand("bench", "Run the Google Benchmark programs and write a merged report");
  cmd->add_option("--out", o->out, "output folder for bench.json, bench.md, bench.html")->capture_default_str();
  cmd->add_option("--compare", o->compare, "an older bench.json: adds a ratio column (above 1 is faster)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--min-time", o->min_time_s, "--benchmark_min_time in seconds")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--filter", o->filter, "--benchmark_filter regex (default: every benchmark)");
  cmd->add_option("--bench-dir", o->bench_dir, "folder of bench_sim and bench_scenario (default: <carbench>/../../bench)");
  cmd->footer(
      "Runs bench_sim and bench_scenario (in <dir of carbench>/../../bench/) with JSON output\n"
      "(--benchmark_out_format=json) and a short --benchmark_min_time, merges them into\n"
      "DIR/bench.json and renders DIR/bench.md and DIR/bench.html (a table per program: name,\n"
      "time, CPU time, iterations, items/s, counters). With --compare each benchmark present in\n"
      "both runs gets a ratio: new/old items per second, or old/new CPU time (above 1 is faster);\n"
      "ratios travel between machines better than absolute times. Exit 1 when a benchmark\n"
      "program fails, 2 when the programs are not built. Details: docs/gating.md.\n"
      "Examples:\n"
      "  carbench bench\n"
      "  carbench bench --out results/bench_new --compare results/bench/bench.json\n"
      "  carbench bench --filter BM_PhysicsStep --min-time 0.2");
  commands().push_back({cmd, [o] {
    return batch::runBench(*o, [](const std::string& line) { fmt::print(stderr, "{}\n", line); });
  }});
}

}  // namespace

void addGateCommands(CLI::App& app) {
  addGate(app);
  addBaseline(app);
  addBench(app);
}

}  // namespace carbench::app

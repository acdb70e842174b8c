// carbench run / validate / list: scenarios and suites.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "app/cli.h"
#include "app/video_options.h"
#include "batch/sweep.h"
#include "batch/validate.h"
#include "control/controller.h"
#include "core/error.h"
#include "core/files.h"
#include "estimation/estimator.h"
#include "scenario/results.h"
#include "scenario/run_tasks.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/world.h"
#include "slam/carmen.h"
#include "slam/localization.h"
#include "slam/pose_graph.h"
#include "io/bag_recorder.h"
#include "io/ros_bag.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string file;
  std::string out;
  std::int64_t seed = -1;
  std::vector<std::string> sets;
  bool quiet = false;
  bool force = false;
  std::shared_ptr<VideoRequest> video;
  std::string bag;  // --bag FILE.bag (ROS 1 bag of the run)
};

// A live line on a terminal; nothing when stderr is a file or --quiet.
scenario::ProgressFn progressLine(const std::string& label, bool quiet) {
  if (quiet || isatty(fileno(stderr)) == 0) return {};
  return [label](double t, double duration) {
    std::fprintf(stderr, "\r%s: %6.1f / %.0f s simulated", label.c_str(), t, duration);
    std::fflush(stderr);
  };
}

void clearProgress(bool quiet) {
  if (!quiet && isatty(fileno(stderr)) != 0) std::fprintf(stderr, "\r\033[K");
}

void printResult(const scenario::RunResult& r, const std::string& dir) {
  printRunStatus(r);
  printMetricsAndCriteria(r);
  fmt::print("  {:.1f} s simulated in {:.2f} s ({:.0f}x real time); files in {}\n", r.sim_time_s, r.wall_time_s,
             r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0, dir);
  fmt::print("  {}\n", r.pass ? "PASS" : "FAIL");
}

std::string metricText(const scenario::RunResult& r, const char* key, int precision) {
  auto it = r.metrics.find(key);
  return it == r.metrics.end() ? "-" : fmt::format("{:.{}f}", it->second, precision);
}

int runOne(const RunOptions& o) {
  const scenario::Scenario sc = scenario::loadScenario(o.file, o.sets);
  const std::int64_t seed = o.seed >= 0 ? o.seed : sc.seed;
  const std::string dir = o.out.empty() ? fmt::format("results/{}/seed_{}", sc.name, seed) : o.out;
  checkOutFolderFree(dir, {"result.json"}, o.force);
  scenario::RunOptions run_options{progressLine(sc.name, o.quiet), {}};
  std::unique_ptr<io::BagRecorder> recorder;
  if (!o.bag.empty()) {
    prepareOutputFile(o.bag);
    recorder = std::make_unique<io::BagRecorder>(o.bag);
    run_options.observers.push_back(recorder.get());
  }
  const auto result = wantsVideo(*o.video) ? runWithVideo(*o.video, sc, seed, run_options)
                                           : scenario::runScenario(sc, seed, run_options);
  clearProgress(o.quiet);
  scenario::writeRunFolder(dir, sc, result);
  if (!o.quiet) printResult(result, dir);
  return result.pass ? 0 : 1;
}


// What failed in a run, for the table's note: the run's reason, or its failed criteria.
std::string failureNote(const scenario::RunResult& r) {
  if (!r.ok()) return r.reason;
  std::vector<std::string> failed;
  for (const auto& c : r.criteria) {
    if (!c.pass) failed.push_back(fmt::format("{} {} {} (actual {:.4g})", c.criterion.metric, c.criterion.op == "max" ? "<=" : ">=", c.criterion.expected, c.actual));
  }
  return fmt::format("{}", fmt::join(failed, "; "));
}

// The suite's table: one row per scenario, the jitter the controller adds (the shipped criteria's
// metric) beside the raw command std.
void printSuiteTable(const std::vector<scenario::RunResult>& results, int failed, const std::string& root) {
  std::size_t w = 8;  // the scenario column fits the longest name
  for (const auto& r : results) w = std::max(w, r.scenario.size());
  fmt::print("\n{:<{}} {:>13} {:>11} {:>14} {:>17} {:>6}  {}\n", "scenario", w, "lateral_rms_m", "yaw_rms_rad", "jitter_std",
             "jitter_excess", "pass", "note");
  for (const auto& r : results) {
    fmt::print("{:<{}} {:>13} {:>11} {:>14} {:>17} {:>6}  {}\n", r.scenario, w, metricText(r, "lateral_rms_m", 4),
               metricText(r, "yaw_rms_rad", 4), metricText(r, "cmd_jitter_std_rad_s", 4), metricText(r, "cmd_jitter_excess_rad_s", 4),
               r.pass ? "yes" : "NO", r.pass ? "" : failureNote(r));
  }
  fmt::print("{} of {} passed; results in {}\n", static_cast<int>(results.size()) - failed, results.size(), root);
}

int runSuite(const RunOptions& o) {
  if (wantsVideo(*o.video)) throw core::ConfigError("--video: renders one scenario; use it with a scenario file, not a suite");
  if (!o.bag.empty()) throw core::ConfigError(fmt::format("{}: --bag records one scenario, not a suite", o.file));
  const scenario::Suite suite = scenario::loadSuite(o.file);
  if (suite.isLeague()) {
    throw core::ConfigError(fmt::format("{}: this suite has a grid or seeds (a league): run it with `carbench sweep {}`", o.file, o.file));
  }
  // Validate every scenario before running any, so bad input fails fast and writes nothing.
  const std::vector<scenario::Scenario> scenarios = scenario::loadSuiteScenarios(suite, o.file, o.sets);
  const std::string root = o.out.empty() ? fmt::format("results/{}", suite.name) : o.out;
  checkOutFolderFree(root, {"suite.json"}, o.force);
  std::vector<scenario::RunResult> results;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const auto& sc = scenarios[i];
    const std::int64_t seed = o.seed >= 0 ? o.seed : sc.seed;
    auto r = scenario::runScenario(sc, seed, progressLine(fmt::format("[{}/{}] {}", i + 1, scenarios.size(), sc.name), o.quiet));
    clearProgress(o.quiet);
    scenario::writeRunFolder((fs::path(root) / sc.name).string(), sc, r);
    if (!o.quiet) {
      fmt::print("[{}/{}] {}: {} ({:.0f}x real time)\n", i + 1, scenarios.size(), sc.name, r.pass ? "pass" : "FAIL",
                 r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0);
    }
    results.push_back(std::move(r));
  }
  std::vector<std::string> names;
  for (const auto& sc : scenarios) names.push_back(sc.name);
  scenario::writeSuiteFile(root, suite.name, names);
  int failed = 0;
  for (const auto& r : results) failed += r.pass ? 0 : 1;
  if (!o.quiet) printSuiteTable(results, failed, root);
  return failed == 0 ? 0 : 1;
}

void addRun(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "Run a scenario (or a suite of them) in closed loop and score it");
  cmd->add_option("scenario", o->file, "scenario or suite JSON file (see scenarios/)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder (default: results/<scenario>/seed_<seed>, or results/<suite>/)");
  cmd->add_option("--seed", o->seed, "seed of every noise stream (default: the scenario's)")->check(CLI::Range(INT64_C(0), INT64_MAX));
  cmd->add_option("--set", o->sets, "override a scenario key, e.g. --set controller.lookahead_gain=0.5 (repeatable)");
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code tells pass (0) / fail (1) / bad input (2)");
  cmd->add_flag("--force", o->force, "write into an --out folder that holds other files (refused otherwise; an earlier run's folder is always rewritten)");
  o->video = addVideoOptions(cmd, false);
  cmd->add_option("--bag", o->bag, "also record the run as a ROS 1 bag (topics: see README, ROS interoperability)");
  cmd->footer(
      "Writes DIR/result.json, DIR/trajectory.csv and DIR/config.json (the resolved configuration).\n"
      "Examples:\n"
      "  carbench run scenarios/standard_track.json\n"
      "  carbench run scenarios/standard_track.json --set controller.type=stanley --seed 3\n"
      "  carbench run scenarios/suites/standard.json");
  commands().push_back({cmd, [o] { return scenario::isSuiteFile(o->file) ? runSuite(*o) : runOne(*o); }});
}

// Every kind of file carbench reads, each read as the command that reads it does: JSON
// configuration files through batch::validateFile; models and worlds as `check`; g2o graphs as
// `posegraph`; CARMEN logs as `slam`; bags as `score` / `tum`.
std::string validateAnyFile(const std::string& f, const std::vector<std::string>& sets) {
  const std::string name = fs::path(f).filename().string();
  auto is = [&name](std::initializer_list<const char*> endings) {
    return std::any_of(endings.begin(), endings.end(), [&name](const char* e) { return name.ends_with(e); });
  };
  if (core::isFolder(f)) throw core::ConfigError(fmt::format("{}: is a folder, expected a file", f));
  if (!is({".json"}) && !sets.empty()) throw core::ConfigError(fmt::format("{}: --set applies to JSON files only", f));
  if (is({".g2o"})) {
    const auto g = slam::readG2o(f);
    return fmt::format("g2o pose graph: {} poses, {} edges", g.poses.size(), g.edges.size());
  }
  if (is({".clf", ".clf.xz", ".clf.gz", ".log", ".log.gz", ".log.xz"})) {
    const auto log = slam::readCarmen(f);
    if (log.scans.empty()) throw core::ConfigError(fmt::format("{}: no FLASER messages", f));
    return fmt::format("CARMEN log: {} scans, {} odometry messages", log.scans.size(), log.odom.size());
  }
  if (is({".bag"})) {
    const auto messages = io::readBag(f);
    std::set<std::string> topics;
    for (const auto& m : messages) topics.insert(m.topic);
    return fmt::format("ROS 1 bag: {} topics with messages, {} messages", topics.size(), messages.size());
  }
  if (is({".urdf", ".xml", ".yaml"})) return loadModelArgument(f);
  return batch::validateFile(f, sets);
}

void addValidate(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("validate", "Check any file carbench reads (scenarios, suites, sweeps, gate files, models, maps, logs, bags) without running it");
  cmd->add_option("files", *files,
                  "scenario, suite, league (a suite with a grid or seeds), sweep or gate (--gate) JSON files; MJCF / URDF "
                  "models and map .yaml (as `check`); .g2o graphs; CARMEN .clf[.xz|.gz] logs; ROS 1 .bag files")->required();
  cmd->add_option("--set", *sets, "overrides to check with the files (not for gate files)");
  cmd->footer(fmt::format(
      "Each file is checked as `run` / `sweep` / `gate` would read it, and the world and the stack of\n"
      "every scenario it names are built (MJCF, URDF, maps), stopping before the first step; a sweep or\n"
      "league builds its first {} distinct configurations. Exit 2 if any file is bad.",
      batch::kMaxBuiltCases));
  commands().push_back({cmd, [files, sets] {
    int bad = 0;
    for (const auto& f : *files) {
      try {
        const std::string what = validateAnyFile(f, *sets);
        fmt::print("{}: ok ({})\n", f, what);
      } catch (const core::ConfigError& e) {
        fmt::print(stderr, "{}\n", e.what());
        ++bad;
      }
    }
    return bad == 0 ? 0 : 2;
  }});
}

// A component table: each name with its one-line description, the default marked.
template <class Table>
void printTable(const char* title, const Table& table) {
  fmt::print("{}:\n", title);
  for (const auto& r : table.rows()) {
    fmt::print("  {:<28} {}{}\n", r.name, r.description, r.name == table.defaultType() ? " (default)" : "");
  }
}

void addList(CLI::App& app) {
  auto* cmd = app.add_subcommand("list", "List controllers, estimators, planners, localization back ends, worlds and scenarios");
  commands().push_back({cmd, [] {
    printTable("controllers (controller.type)", control::controllerTable());
    printTable("estimators (estimator.type)", estimation::estimatorTable());
    printTable("planners (planner.type)", scenario::plannerTable());
    printTable("localization (localization.type)", slam::localizationTable());
    // Absolute, so the printed command runs from any folder.
    const fs::path data = fs::absolute(sim::dataDir()).lexically_normal();
    auto listDir = [](const fs::path& dir, bool describe) {
      std::vector<fs::path> files;
      if (core::isFolder(dir)) {
        for (const auto& e : fs::directory_iterator(dir)) {
          if (e.path().extension() == ".json" || e.path().extension() == ".xml" || e.path().extension() == ".yaml") files.push_back(e.path());  // .yaml: map_server maps
        }
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        std::string what;
        if (describe) {
          try {
            const auto j = core::loadJsonFile(f.string());
            if (j.contains("description") && j["description"].is_string()) what = j["description"].get<std::string>();
          } catch (const core::ConfigError&) {
            what = "(unreadable)";
          }
          if (what.size() > 90) what = what.substr(0, 87) + "...";
        }
        fmt::print("  {:<28} {}\n", describe ? f.filename().string() : f.stem().string(), what);
      }
    };
    fmt::print("worlds (world.file):\n");
    listDir(data / "worlds", false);
    fmt::print("scenarios (carbench run {}/NAME):\n", (data / "scenarios").string());
    listDir(data / "scenarios", true);
    fmt::print("suites (carbench run {0}/NAME; one with a grid or seeds: carbench sweep {0}/NAME):\n",
               (data / "scenarios" / "suites").string());
    listDir(data / "scenarios" / "suites", true);
    return 0;
  }});
}

}  // namespace

void addScenarioCommands(CLI::App& app) {
  addRun(app);
  addValidate(app);
  addList(app);
}

}  // namespace carbench::app

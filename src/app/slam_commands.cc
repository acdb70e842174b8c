// carbench posegraph / slam / eval-relations: the SLAM tools on files (pose graphs, laser logs,
// trajectories). Thin: the work is in src/slam.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "app/cli.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "core/params.h"
#include "io/bag_scans.h"
#include "scenario/results.h"
#include "slam/carmen.h"
#include "slam/lidar_slam.h"
#include "slam/pose_graph.h"
#include "slam/reference_relations.h"
#include "slam/trajectory_metrics.h"

namespace carbench::app {

namespace {

// DIR/result.json in the form of a run's result (scenario = `name`, metrics, config_sha256 of
// `config`, pass), so that `carbench gate` compares real-data figures as it compares runs
// (scripts/gate-full.sh). `config` names its input files by file name only: the hash does not
// depend on where the data sit.
void writeDataResult(const std::string& dir, const std::string& name, const core::Json& config,
                     const std::map<std::string, double>& metrics) {
  createOutFolder(dir);
  core::Json m = core::Json::object();
  for (const auto& [k, v] : metrics) m[k] = std::isfinite(v) ? core::Json(v) : core::Json(nullptr);
  const core::Json r{{"scenario", name},      {"seed", 0},
                     {"version", scenario::version()}, {"commit", scenario::commitId()},
                     {"config_sha256", scenario::sha256Hex(config.dump())}, {"config", config},
                     {"status", "ok"},        {"reason", ""},
                     {"metrics", m},          {"criteria", core::Json::array()},
                     {"pass", true}};
  core::writeFileAtomic(dir + "/result.json", r.dump(2) + "\n");
}

std::string fileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }
std::string fileStem(const std::string& path) {
  std::string name = fileName(path);
  for (const char* ext : {".xz", ".gz", ".g2o", ".clf", ".log", ".tum"}) {
    if (name.size() > std::strlen(ext) && name.ends_with(ext)) name.resize(name.size() - std::strlen(ext));
  }
  return name;
}

struct PoseGraphCliOptions {
  std::string file;
  std::string out;
  std::string result;
  std::string name;
  std::string guess = "auto";
  std::string truth;
  int max_iterations = 100;
  double loop_huber = 0.0;
};

void addPoseGraphCommand(CLI::App& app) {
  auto o = std::make_shared<PoseGraphCliOptions>();
  auto* cmd = app.add_subcommand("posegraph", "Optimize a 2D pose graph (g2o VERTEX_SE2 / EDGE_SE2) with Ceres");
  cmd->add_option("file", o->file, "the g2o file")->required();
  cmd->add_option("--out", o->out, "write the optimized graph here (g2o)");
  cmd->add_option("--initial-guess", o->guess, "file | spanning_tree | lago | auto (the lowest-cost of these)")
      ->check(CLI::IsMember({"file", "spanning_tree", "lago", "auto"}))
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "Levenberg-Marquardt iteration limit")->capture_default_str();
  cmd->add_option("--loop-huber", o->loop_huber, "Huber scale on loop-closure edges (0: plain least squares)")
      ->capture_default_str();
  cmd->add_option("--ground-truth", o->truth, "true poses `x y theta` per vertex: also print the ATE (m)");
  cmd->add_option("--result", o->result,
                  "also write DIR/result.json: posegraph_chi2 (g2o's), posegraph_converged, posegraph_iterations as a run's "
                  "metrics, for carbench gate");
  cmd->add_option("--name", o->name, "the case name in --result (default: the file name without .g2o)");
  cmd->footer(
      "Edges are read and scored as g2o defines them: the error t2v(Z^-1 (X_i^-1 X_j)), its translation in the\n"
      "measurement's frame, weighted there by the edge's information. Every cost is printed twice, labelled:\n"
      "g2o's chi2 (sum e^T Omega e) and Ceres' cost (0.5 * chi2). Pose 0 is held fixed; sparse normal Cholesky,\n"
      "analytic SE(2) Jacobians. Prints the iterations and the solve time.\n"
      "Examples:\n"
      "  carbench posegraph ../shared/data/slam/posegraph/input_M3500_g2o.g2o --out m3500_opt.g2o\n"
      "  carbench posegraph manhattanOlson3500_g2o.g2o --ground-truth manhattanOlson3500_nodes_groundTruth.dat\n"
      "Exit codes: 0 converged, 1 the solver stopped without converging, 2 bad input.");
  commands().push_back({cmd, [o] {
    if (!o->out.empty()) prepareOutputFile(o->out);
    int skipped = 0;
    slam::PoseGraph g = slam::readG2o(o->file, &skipped);
    int loops = 0;
    for (const auto& e : g.edges) loops += e.loop ? 1 : 0;
    fmt::print("{}: {} poses, {} edges ({} loop closures){}\n", o->file, g.poses.size(), g.edges.size(), loops,
               skipped > 0 ? fmt::format(", {} non-SE(2) lines skipped", skipped) : "");
    const double file_cost = slam::poseGraphCost(g);
    slam::PoseGraphOptions po;
    po.initial_guess = o->guess;
    po.max_iterations = o->max_iterations;
    po.loop_loss = "huber";
    po.loop_loss_scale = o->loop_huber;
    const auto s = slam::optimizePoseGraph(g, po);
    auto costs = [](double ceres_cost) { return fmt::format("chi2 {:.6g}, Ceres cost {:.6g}", 2.0 * ceres_cost, ceres_cost); };
    fmt::print("file's poses: {}\n", costs(file_cost));
    fmt::print("initial guess: {}: {}\n", s.initial_guess, costs(s.initial_cost));
    fmt::print("final: {}  iterations: {}  time: {:.1f} ms  {}\n", costs(s.final_cost), s.iterations, s.time_ms,
               s.converged ? "converged" : "NOT converged");
    fmt::print("solver: {}\n", s.message);
    if (!o->truth.empty()) {
      const auto truth = slam::readPoseList(o->truth);
      if (truth.size() != g.poses.size()) {
        throw core::ConfigError(fmt::format("{}: {} poses, the graph has {}", o->truth, truth.size(), g.poses.size()));
      }
      fmt::print("ATE against {}: {:.4f} m (RMS after SE(2) alignment)\n", o->truth, slam::ateRmse(g.poses, truth));
    }
    if (!o->out.empty()) {
      slam::writeG2o(g, o->out);
      fmt::print("written: {}\n", o->out);
    }
    if (!o->result.empty()) {
      const core::Json config{{"command", "posegraph"}, {"file", fileName(o->file)}, {"initial_guess", o->guess},
                              {"max_iterations", o->max_iterations}, {"loop_huber", o->loop_huber}};
      writeDataResult(o->result, o->name.empty() ? fileStem(o->file) : o->name, config,
                      {{"posegraph_chi2", 2.0 * s.final_cost},
                       {"posegraph_converged", s.converged ? 1.0 : 0.0},
                       {"posegraph_iterations", static_cast<double>(s.iterations)}});
      fmt::print("written: {}/result.json\n", o->result);
    }
    return s.converged ? 0 : 1;
  }});
}

struct SlamCliOptions {
  std::string log;
  std::string scan_topic = "/scan";
  std::string odom_topic = "/wheel_odom";
  std::string out = "results/slam";
  std::string params;
  std::vector<std::string> sets;
  int max_lines = 0;
  bool quiet = false;
  bool force = false;
};

// Progress of the scan loop on stderr (wall clock, for display only): on a terminal one line
// updated in place (scans done / total, keyframes, loop closures, ETA); otherwise a plain line at
// every tenth of the scans; nothing with --quiet.
class SlamProgress {
 public:
  SlamProgress(std::size_t total, bool quiet)
      : total_(total), terminal_(!quiet && isatty(fileno(stderr)) != 0), lines_(!quiet && !terminal_) {}
  void update(std::size_t done, const slam::LidarSlam& slam) {
    const auto now = Clock::now();
    if (terminal_) {
      if (now - last_ < std::chrono::milliseconds(250) && done < total_) return;
      last_ = now;
      std::fprintf(stderr, "\r\033[K%s", line(done, slam, now).c_str());
    } else if (lines_ && total_ > 0 && done * 10 / total_ != done_tenths_) {
      done_tenths_ = done * 10 / total_;
      std::fprintf(stderr, "%s\n", line(done, slam, now).c_str());
    }
  }
  ~SlamProgress() {
    if (terminal_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string line(std::size_t done, const slam::LidarSlam& slam, Clock::time_point now) const {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? elapsed * static_cast<double>(total_ - done) / static_cast<double>(done) : 0.0;
    return fmt::format("slam: {}/{} scans, {} keyframes, {} loop closures, {:.0f} s left", done, total_,
                       slam.keyframes().size(), slam.loops().size(), eta);
  }
  std::size_t total_;
  bool terminal_, lines_;
  std::size_t done_tenths_ = 0;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_{};
};

// The scans of a log with the odometry pose at each, from a CARMEN log or a bag.
struct ScanLog {
  struct Scan {
    core::LaserScan scan;
    core::Pose2 odom;
    double v = 0.0, w = 0.0;
  };
  std::vector<Scan> scans;
  core::Pose2 laser_mount;
  std::size_t odom_messages = 0;
  int lines = 0, skipped_lines = 0, scans_outside_odometry = 0;
  double duration_s = 0.0;
};

ScanLog readScanLog(const SlamCliOptions& o) {
  ScanLog out;
  if (std::filesystem::path(o.log).extension() == ".bag") {
    io::BagScanLog bag = io::readBagScans(o.log, o.scan_topic, o.odom_topic);
    for (auto& s : bag.scans) out.scans.push_back({std::move(s.scan), s.odom, s.v, s.w});
    out.laser_mount = bag.laser_mount;
    out.scans_outside_odometry = bag.scans_outside_odometry;
    out.duration_s = bag.duration_s;
    out.odom_messages = io::bagTopics(o.log).at(o.odom_topic).count;
    if (!bag.mount_from_tf) fmt::print(stderr, "carbench slam: warning: no base_link -> laser in /tf_static; laser assumed at base_link\n");
    return out;
  }
  slam::CarmenLog log = slam::readCarmen(o.log, o.max_lines);
  if (log.scans.empty()) throw core::ConfigError(fmt::format("{}: no FLASER messages", o.log));
  for (auto& s : log.scans) out.scans.push_back({std::move(s.scan), s.odom});
  out.odom_messages = log.odom.size();
  out.lines = log.lines;
  out.skipped_lines = log.skipped_lines;
  out.duration_s = out.scans.back().scan.stamp - out.scans.front().scan.stamp;
  return out;
}

// The SLAM parameters: --params FILE, then every --set.
slam::SlamParams readSlamParams(const SlamCliOptions& o) {
  core::Json cfg = core::Json::object();
  std::string source = "--set";
  if (!o.params.empty()) {
    cfg = core::loadJsonFile(o.params);
    source = o.params;
  }
  for (const auto& s : o.sets) core::applyOverride(cfg, s);
  return core::readParams<slam::SlamParams>(&cfg, source);
}

// Seconds of wall-clock time since `t0` (the timing figures of result.json).
double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct SlamTiming {
  double read_s = 0.0, slam_s = 0.0, map_s = 0.0;
  double speedup(double duration_s) const { return duration_s / std::max(1e-9, slam_s + map_s); }
};

int scanContextLoops(const slam::LidarSlam& slam) {
  int n = 0;
  for (const auto& l : slam.loops()) n += l.scan_context ? 1 : 0;
  return n;
}

// OUT/result.json: what was read, what SLAM found, the timing and the parameters.
core::Json slamResultJson(const SlamCliOptions& o, const ScanLog& log, const slam::LidarSlam& slam,
                          const slam::SlamParams& params, const SlamTiming& timing) {
  const auto& st = slam.stats();
  core::Json r;
  r["log"] = o.log;
  r["lines"] = log.lines;
  r["scans"] = st.scans;
  r["odom_messages"] = log.odom_messages;
  r["scans_outside_odometry"] = log.scans_outside_odometry;
  r["skipped_lines"] = log.skipped_lines;
  r["log_duration_s"] = log.duration_s;
  r["keyframes"] = slam.keyframes().size();
  r["loop_closures"] = slam.loops().size();
  r["loop_closures_scan_context"] = scanContextLoops(slam);
  r["loop_candidates"] = st.loop_candidates;
  r["loop_rejected"] = st.loop_rejected;
  r["icp_failures"] = st.icp_failures;
  r["icp_failure_reasons"] = st.icp_failure_reasons;
  r["non_finite_ranges"] = st.non_finite_ranges;
  r["optimizations"] = st.optimizations;
  r["final_cost"] = st.last_optimization.final_cost;
  r["final_iterations"] = st.last_optimization.iterations;
  r["timing"] = {{"read_s", timing.read_s}, {"slam_s", timing.slam_s}, {"map_s", timing.map_s},
                 {"icp_ms_per_scan", st.icp_ms / std::max(1, st.scans)}, {"loop_search_ms", st.loop_ms},
                 {"optimize_ms", st.optimize_ms}, {"speedup_vs_log", timing.speedup(log.duration_s)}};
  r["params"] = core::toJson(params);
  return r;
}

void printSlamSummary(const SlamCliOptions& o, const ScanLog& log, const slam::LidarSlam& slam, const SlamTiming& timing) {
  const auto& st = slam.stats();
  if (st.non_finite_ranges > 0) fmt::print(stderr, "carbench slam: warning: {} NaN ranges dropped\n", st.non_finite_ranges);
  fmt::print("{}: {} scans over {:.1f} s, {} keyframes, {} loop closures ({} via Scan Context), {} ICP fallbacks\n", o.log,
             st.scans, log.duration_s, slam.keyframes().size(), slam.loops().size(), scanContextLoops(slam), st.icp_failures);
  const double other_s = timing.slam_s - (st.icp_ms + st.loop_ms + st.optimize_ms) / 1000.0;
  fmt::print("time: read {:.2f} s, slam {:.2f} s = ICP {:.2f} s ({:.3f} ms/scan) + loop search {:.2f} s + pose graph {:.2f} s + the rest {:.2f} s, map {:.2f} s: {:.1f}x faster than the log\n",
             timing.read_s, timing.slam_s, st.icp_ms / 1000.0, st.icp_ms / std::max(1, st.scans), st.loop_ms / 1000.0,
             st.optimize_ms / 1000.0, other_s, timing.map_s, timing.speedup(log.duration_s));
  fmt::print("written: {}/{{trajectory.tum, loops.tsv, map.yaml, map.pgm, map.png, graph.g2o, result.json}}\n", o.out);
}

// The accepted loop closures with their keyframes' stamps (OUT/loops.tsv).
std::vector<slam::LoopRecord> loopRecords(const slam::LidarSlam& slam) {
  std::vector<slam::LoopRecord> out;
  const auto& kf = slam.keyframes();
  for (const auto& l : slam.loops()) {
    out.push_back({kf.at(l.from).stamp, kf.at(l.to).stamp, l.measurement, l.rmse_m, l.scan_context});
  }
  return out;
}

int runSlamCommand(const SlamCliOptions& o) {
  const auto params = readSlamParams(o);
  checkOutFolderFree(o.out, {"trajectory.tum"}, o.force);
  SlamTiming timing;
  const auto t0 = std::chrono::steady_clock::now();
  const ScanLog log = readScanLog(o);
  timing.read_s = secondsSince(t0);
  createOutFolder(o.out);  // only once the log has been read: bad input leaves nothing
  const auto t1 = std::chrono::steady_clock::now();
  slam::LidarSlam slam(params);
  slam.setLaserMount(log.laser_mount);
  {
    SlamProgress progress(log.scans.size(), o.quiet);
    for (std::size_t i = 0; i < log.scans.size(); ++i) {
      const auto& s = log.scans[i];
      slam.addScan(s.scan, s.odom, s.v, s.w);
      progress.update(i + 1, slam);
    }
  }
  slam.finish();
  timing.slam_s = secondsSince(t1);
  const auto t2 = std::chrono::steady_clock::now();
  const auto grid = slam.buildMap();
  timing.map_s = secondsSince(t2);
  core::writeFileAtomic(o.out + "/trajectory.tum", slam::formatTum(slam.trajectory()));
  core::writeFileAtomic(o.out + "/loops.tsv", slam::formatLoops(loopRecords(slam)));
  core::writeMapYaml(grid, o.out + "/map");
  core::writeGridPng(grid, o.out + "/map.png");
  slam::writeG2o(slam.graph(), o.out + "/graph.g2o");
  core::writeFileAtomic(o.out + "/result.json", slamResultJson(o, log, slam, params, timing).dump(2) + "\n");
  printSlamSummary(o, log, slam, timing);
  return 0;
}

void addSlamCommand(CLI::App& app) {
  auto o = std::make_shared<SlamCliOptions>();
  auto* cmd = app.add_subcommand("slam", "Run lidar odometry + loop closure + pose graph on a laser log (CARMEN .clf / .clf.xz, or a ROS 1 bag)");
  cmd->add_option("log", o->log, "the log: CARMEN .clf / .clf.xz, or a .bag (a carbench run recorded with --bag, or a real car's)")->required();
  cmd->add_option("--scan-topic", o->scan_topic, "bag input: the sensor_msgs/LaserScan topic")->capture_default_str();
  cmd->add_option("--odom-topic", o->odom_topic, "bag input: the nav_msgs/Odometry topic that seeds ICP")->capture_default_str();
  cmd->add_option("--out", o->out, "output folder: trajectory.tum, loops.tsv, map.yaml + map.pgm, map.png, graph.g2o, result.json")
      ->capture_default_str();
  cmd->add_option("--params", o->params, "a JSON file with SLAM parameters (see carbench params / docs/parameters.md, localization.*)");
  cmd->add_option("--set", o->sets, "override a parameter, e.g. --set icp.max_iterations=10 (repeatable)");
  cmd->add_option("--max-lines", o->max_lines, "read only the first N lines of the log (0: all)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr (the summary still prints)");
  cmd->add_flag("--force", o->force, "write into an --out folder that holds other files (refused otherwise; an earlier slam folder is rewritten)");
  cmd->footer(
      "Odometry is the log's raw odometry (FLASER odom_x odom_y odom_theta; in a bag the --odom-topic pose at each\n"
      "scan's stamp, the laser mount from /tf_static) refined by scan-to-submap ICP. NaN\n"
      "ranges in a bag (REP-117 invalid) are dropped and counted; in a CARMEN log they are a broken line (exit 2). The trajectory has one TUM line per scan (map frame), stamped with the\n"
      "scan's time (CARMEN: the ipc_timestamp). loops.tsv has one line per accepted loop closure, tab-separated\n"
      "under a header: t_from t_to (the two keyframes' stamps, s), x y yaw (the newer keyframe's pose in the\n"
      "older's frame, m and rad), rmse_m (ICP), scan_context (1: found by Scan Context, 0: by proximity).\n"
      "Examples:\n"
      "  carbench slam ../shared/data/slam/laser_logs/intel.clf.xz --out results/slam/intel\n"
      "  carbench eval-relations results/slam/intel/trajectory.tum --reference ../shared/data/slam/reference/intel-corrected.log.gz \\\n"
      "      --log ../shared/data/slam/laser_logs/intel.clf.xz --loops results/slam/intel/loops.tsv\n"
      "Exit codes: 0 done, 2 bad input (malformed log line, unknown parameter).");
  commands().push_back({cmd, [o] { return runSlamCommand(*o); }});
}

struct RelationsCliOptions {
  std::string traj;
  std::string relations;
  std::string reference;
  std::string log;
  std::string loops;
  std::string write_relations;
  std::string json;
  std::string result;
  std::string name;
  double max_gap_s = 1.0;
  double stamp_tolerance_ms = 5.0;
  int global_pairs = 2000;
  std::uint64_t seed = 2009;
  double loop_max_trans_m = 0.2;
  double loop_max_rot_deg = 2.0;
  double loop_max_ref_gap_s = 2.0;
};

// The two forms: TRAJ RELATIONS, or TRAJ --reference CORRECTED --log RAW [--loops ...]. Output
// files are checked before any work so that a bad path fails first and nothing is half-written.
void checkEvalRelationsForm(const RelationsCliOptions& o) {
  const bool file_form = !o.relations.empty(), reference_form = !o.reference.empty() || !o.log.empty();
  if (file_form == reference_form) {
    throw core::ConfigError("eval-relations: give either a RELATIONS file or --reference CORRECTED --log RAW (see --help)");
  }
  if (reference_form && (o.reference.empty() || o.log.empty())) {
    throw core::ConfigError("eval-relations: --reference and --log go together (the corrected log and its raw log)");
  }
  if (file_form && (!o.loops.empty() || !o.write_relations.empty())) {
    throw core::ConfigError("eval-relations: --loops and --write-relations need --reference and --log");
  }
  if (!o.write_relations.empty()) prepareOutputFile(o.write_relations);
  if (!o.json.empty()) prepareOutputFile(o.json);
}

core::Json relationErrorJson(const slam::RelationError& e, std::size_t relations) {
  return {{"relations", relations},          {"used", e.used},
          {"skipped", e.skipped},            {"trans_mean_m", e.trans_mean_m},
          {"trans_std_m", e.trans_std_m},    {"rot_mean_rad", e.rot_mean_rad},
          {"rot_std_rad", e.rot_std_rad},    {"trans_sq_mean_m2", e.trans_sq_mean_m2},
          {"rot_sq_mean_rad2", e.rot_sq_mean_rad2}};
}

int runRelationsFile(const RelationsCliOptions& o, const std::vector<slam::StampedPose>& traj) {
  const auto rel = slam::readRelations(o.relations);
  const auto e = slam::evaluateRelations(traj, rel, o.max_gap_s);
  if (e.used == 0) throw core::ConfigError(fmt::format("{}: no relation falls inside {}", o.relations, o.traj));
  fmt::print("relations: {} used, {} skipped\n", e.used, e.skipped);
  fmt::print("translation: mean {:.4f} m  std {:.4f} m  (mean squared {:.6f} m^2)\n", e.trans_mean_m, e.trans_std_m, e.trans_sq_mean_m2);
  fmt::print("rotation:    mean {:.4f} rad  std {:.4f} rad  (mean squared {:.6f} rad^2)\n", e.rot_mean_rad, e.rot_std_rad, e.rot_sq_mean_rad2);
  if (!o.json.empty()) core::writeFileAtomic(o.json, core::Json{{"relations", relationErrorJson(e, rel.size())}}.dump(2) + "\n");
  return 0;
}

// What the reference form computes, for printing and --json.
struct ReferenceEvaluation {
  slam::ReferenceMatch match;
  std::vector<slam::Relation> local, global;
  slam::RelationError local_error, global_error;
  std::optional<slam::LoopPrecision> loops;
};

slam::ReferenceMatch matchReferenceLogs(const RelationsCliOptions& o) {
  const slam::CarmenLog corrected = slam::readCarmen(o.reference);
  if (corrected.scans.empty()) throw core::ConfigError(fmt::format("{}: no FLASER messages", o.reference));
  const slam::CarmenLog raw = slam::readCarmen(o.log);
  const auto m = slam::matchReference(raw, corrected, {.stamp_tolerance_s = o.stamp_tolerance_ms / 1000.0});
  if (m.matched < 2) {
    throw core::ConfigError(fmt::format("{}: only {} of its {} scans match a scan of {} (by logger stamp {}, by ranges {})",
                                        o.reference, m.matched, m.reference_scans, o.log, m.matched_by_stamp, m.matched_by_ranges));
  }
  return m;
}

slam::LoopPrecisionOptions loopOptions(const RelationsCliOptions& o) {
  return {.max_trans_m = o.loop_max_trans_m, .max_rot_rad = core::degToRad(o.loop_max_rot_deg),
          .max_reference_gap_s = o.loop_max_ref_gap_s};
}

void printReferenceEvaluation(const RelationsCliOptions& o, const ReferenceEvaluation& r) {
  const auto& m = r.match;
  fmt::print("reference: {} of {} scans of {} matched to {} by {} (logger stamp within {} ms: {}, identical ranges: {}), {} unmatched\n",
             m.matched, m.reference_scans, o.reference, o.log, m.method == slam::MatchMethod::kLoggerStamp ? "logger stamp" : "ranges",
             o.stamp_tolerance_ms, m.matched_by_stamp, m.matched_by_ranges, m.unmatched);
  if (m.method == slam::MatchMethod::kLoggerStamp && m.stamp_range_mismatches > 0) {
    fmt::print(stderr, "carbench eval-relations: warning: {} stamp matches have different ranges\n", m.stamp_range_mismatches);
  }
  const auto line = [](const std::string& label, const slam::RelationError& e) {
    fmt::print("{}: {} used, {} skipped: translation {:.4f} +- {:.4f} m, rotation {:.3f} +- {:.3f} deg\n", label, e.used, e.skipped,
               e.trans_mean_m, e.trans_std_m, core::radToDeg(e.rot_mean_rad), core::radToDeg(e.rot_std_rad));
  };
  line("local relations (consecutive reference scans)", r.local_error);
  line(fmt::format("global relations ({} seeded pairs)", r.global.size()), r.global_error);
  if (r.loops) {
    const auto& p = *r.loops;
    const std::string share = p.evaluated() > 0 ? fmt::format("{:.1f} %", 100.0 * p.precision()) : "none evaluated";
    fmt::print("loop closures: {} correct / {} evaluated ({}), {} skipped (no reference scan within {} s); within {} m and {} deg; "
               "mean error {:.4f} m, {:.3f} deg\n",
               p.correct, p.evaluated(), share, p.skipped, o.loop_max_ref_gap_s, o.loop_max_trans_m, o.loop_max_rot_deg,
               p.trans_mean_m, core::radToDeg(p.rot_mean_rad));
  }
}

core::Json referenceJson(const RelationsCliOptions& o, const ReferenceEvaluation& r) {
  const auto& m = r.match;
  core::Json j = {{"trajectory", o.traj}, {"reference", o.reference}, {"log", o.log}};
  j["match"] = {{"method", slam::matchMethodName(m.method)}, {"reference_scans", m.reference_scans}, {"matched", m.matched},
                {"unmatched", m.unmatched}, {"matched_by_stamp", m.matched_by_stamp}, {"matched_by_ranges", m.matched_by_ranges},
                {"stamp_range_mismatches", m.stamp_range_mismatches}, {"stamp_tolerance_s", o.stamp_tolerance_ms / 1000.0}};
  j["local"] = relationErrorJson(r.local_error, r.local.size());
  j["global"] = relationErrorJson(r.global_error, r.global.size());
  j["global"]["pairs_requested"] = o.global_pairs;
  j["global"]["seed"] = o.seed;
  if (r.loops) {
    const auto& p = *r.loops;
    j["loops"] = {{"file", o.loops}, {"correct", p.correct}, {"wrong", p.wrong}, {"evaluated", p.evaluated()},
                  {"skipped", p.skipped}, {"precision", p.precision()}, {"trans_mean_m", p.trans_mean_m},
                  {"rot_mean_rad", p.rot_mean_rad}, {"max_trans_m", o.loop_max_trans_m},
                  {"max_rot_rad", core::degToRad(o.loop_max_rot_deg)}, {"max_reference_gap_s", o.loop_max_ref_gap_s}};
  }
  return j;
}

std::string relationsFileText(const ReferenceEvaluation& r) {
  return "# local relations: consecutive reference scans (t1 t2 x y z roll pitch yaw)\n" + slam::formatRelations(r.local) +
         "# global relations: seeded pairs across the trajectory\n" + slam::formatRelations(r.global);
}

// --result: the reference evaluation as a run's result for carbench gate.
void writeReferenceResult(const RelationsCliOptions& o, const ReferenceEvaluation& r) {
  const core::Json config{{"command", "eval-relations"}, {"reference", fileName(o.reference)}, {"log", fileName(o.log)},
                          {"global_pairs", o.global_pairs}, {"seed", o.seed}, {"max_gap_s", o.max_gap_s},
                          {"stamp_tolerance_ms", o.stamp_tolerance_ms}, {"loops", !o.loops.empty()},
                          {"loop_max_trans_m", o.loop_max_trans_m}, {"loop_max_rot_deg", o.loop_max_rot_deg},
                          {"loop_max_ref_gap_s", o.loop_max_ref_gap_s}};
  std::map<std::string, double> m{{"rel_local_trans_m", r.local_error.trans_mean_m},
                                  {"rel_local_rot_rad", r.local_error.rot_mean_rad},
                                  {"rel_global_trans_m", r.global_error.trans_mean_m},
                                  {"rel_global_rot_rad", r.global_error.rot_mean_rad}};
  if (r.loops && r.loops->evaluated() > 0) m["loop_precision"] = r.loops->precision();
  writeDataResult(o.result, o.name.empty() ? fileStem(o.log) : o.name, config, m);
  fmt::print("written: {}/result.json\n", o.result);
}

int runReference(const RelationsCliOptions& o, const std::vector<slam::StampedPose>& traj) {
  const auto loops = o.loops.empty() ? std::vector<slam::LoopRecord>{} : slam::readLoops(o.loops);
  ReferenceEvaluation r;
  r.match = matchReferenceLogs(o);
  r.local = slam::localRelations(r.match.poses);
  r.global = slam::globalRelations(r.match.poses, o.global_pairs, o.seed);
  r.local_error = slam::evaluateRelations(traj, r.local, o.max_gap_s);
  r.global_error = slam::evaluateRelations(traj, r.global, o.max_gap_s);
  if (r.local_error.used + r.global_error.used == 0) {
    throw core::ConfigError(fmt::format("{}: no relation built from {} falls inside it (a trajectory of another log?)", o.traj, o.reference));
  }
  if (!o.loops.empty()) r.loops = slam::evaluateLoops(loops, r.match.poses, traj, loopOptions(o));
  printReferenceEvaluation(o, r);
  if (!o.write_relations.empty()) core::writeFileAtomic(o.write_relations, relationsFileText(r));
  if (!o.json.empty()) core::writeFileAtomic(o.json, referenceJson(o, r).dump(2) + "\n");
  if (!o.result.empty()) writeReferenceResult(o, r);
  return 0;
}

void addEvalRelationsOptions(CLI::App* cmd, RelationsCliOptions* o) {
  cmd->add_option("trajectory", o->traj, "TUM trajectory: t x y z qx qy qz qw (carbench slam's trajectory.tum)")->required();
  cmd->add_option("relations", o->relations, "first form: relations t1 t2 x y z roll pitch yaw (true motion from t1 to t2)");
  cmd->add_option("--reference", o->reference, "second form: the corrected CARMEN log (.log, .gz, .xz) whose FLASER poses are the reference");
  cmd->add_option("--log", o->log, "second form: the raw CARMEN log the trajectory was computed from (.clf, .clf.xz, .gz)");
  cmd->add_option("--loops", o->loops, "second form: carbench slam's loops.tsv: also print the loop-closure precision");
  cmd->add_option("--write-relations", o->write_relations, "second form: write the relations built here (readable by the first form)");
  cmd->add_option("--json", o->json, "write the figures as JSON (angles in rad)");
  cmd->add_option("--result", o->result,
                  "second form: also write DIR/result.json with rel_local_trans_m, rel_local_rot_rad, rel_global_trans_m, "
                  "rel_global_rot_rad (means) and loop_precision as a run's metrics, for carbench gate");
  cmd->add_option("--name", o->name, "the case name in --result (default: the log's file name without extensions)");
  cmd->add_option("--max-gap", o->max_gap_s, "a relation time farther than this from trajectory poses is skipped (s)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--stamp-tolerance", o->stamp_tolerance_ms, "logger-stamp matching of reference to raw scans (ms)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--global-pairs", o->global_pairs, "number of global relations (distinct pairs)")->check(CLI::Range(1, 10000000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the global pairs (std::mt19937_64)")->capture_default_str();
  cmd->add_option("--loop-max-trans", o->loop_max_trans_m, "a closure is correct within this translation error (m)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--loop-max-rot", o->loop_max_rot_deg, "... and this rotation error (deg)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--loop-max-ref-gap", o->loop_max_ref_gap_s, "a closure stamp needs a reference scan this near (s), else it is skipped")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
}

void addEvalRelationsCommand(CLI::App& app) {
  auto o = std::make_shared<RelationsCliOptions>();
  auto* cmd = app.add_subcommand("eval-relations", "Relation-based error of a trajectory (Kuemmerle et al. 2009), from a relations file or a corrected log");
  addEvalRelationsOptions(cmd, o.get());
  cmd->footer(
      "First form, TRAJ RELATIONS: prints the mean and std of the translational (m) and rotational (rad) error over\n"
      "the relations, and the mean squared errors.\n"
      "Second form, TRAJ --reference CORRECTED --log RAW: the corrected log's scans are matched to the raw log's,\n"
      "by logger timestamp (the FLASER line's last field) within --stamp-tolerance or by identical ranges,\n"
      "whichever matches more (both counts printed, and the unmatched), and stamped with the raw scans'\n"
      "ipc_timestamp, the times of trajectory.tum. Relation motion = ref_i^-1 * ref_j (in i's frame):\n"
      "  local:  each matched reference scan with the next;\n"
      "  global: --global-pairs distinct pairs across the trajectory, drawn by std::mt19937_64 seeded with --seed\n"
      "          (index = rng() % n: the same pairs on every run and platform).\n"
      "Each set prints: used and skipped relations, translation mean +- std (m), rotation mean +- std (deg).\n"
      "With --loops: loop-closure precision. A closure is correct when its measured pose (x y yaw) is within\n"
      "--loop-max-trans and --loop-max-rot of the reference motion between its two stamps. A stamp without a\n"
      "reference scan uses the nearest reference scan within --loop-max-ref-gap and chains the trajectory's own\n"
      "motion from that scan's stamp to it; closures with no reference scan that near are skipped and counted.\n"
      "Poses at relation times are interpolated in the trajectory. --json: the same figures, angles in rad\n"
      "(the unit is in each key); --write-relations: local then global relations, `#` separated.\n"
      "Examples:\n"
      "  carbench eval-relations results/slam/fr079/trajectory.tum \\\n"
      "      --reference ../shared/data/slam/reference/freiburg-079-corrected.log.gz \\\n"
      "      --log ../shared/data/slam/laser_logs/fr079.clf.xz --loops results/slam/fr079/loops.tsv --json fr079_rel.json\n"
      "  carbench eval-relations results/slam/intel/trajectory.tum intel.relations\n"
      "Exit codes: 0 evaluated, 2 bad input (unreadable or malformed file, named with the line; fewer than two\n"
      "reference scans matched; no relation inside the trajectory; options of the two forms mixed). Nothing is\n"
      "written on exit 2.");
  commands().push_back({cmd, [o] {
    checkEvalRelationsForm(*o);
    const auto traj = slam::readTum(o->traj);
    return o->relations.empty() ? runReference(*o, traj) : runRelationsFile(*o, traj);
  }});
}
}  // namespace

void addSlamCommands(CLI::App& app) {
  addPoseGraphCommand(app);
  addSlamCommand(app);
  addEvalRelationsCommand(app);
}

}  // namespace carbench::app

// carbench posegraph / slam / eval-relations: the SLAM tools on files (pose graphs, laser logs,
// trajectories). Thin: the work is in src/slam.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "app/cli.h"
#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "core/params.h"
#include "io/bag_scans.h"
#include "slam/carmen.h"
#include "slam/lidar_slam.h"
#include "slam/pose_graph.h"
#include "slam/trajectory_metrics.h"

namespace carbench::app {

namespace {

struct PoseGraphCliOptions {
  std::string file;
  std::string out;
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
    if (!o->out.empty()) checkWritable(o->out);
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
    po.loop_huber = o->loop_huber;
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
  fmt::print("written: {}/{{trajectory.tum, map.yaml, map.pgm, map.png, graph.g2o, result.json}}\n", o.out);
}

int runSlamCommand(const SlamCliOptions& o) {
  const auto params = readSlamParams(o);
  std::filesystem::create_directories(o.out);
  SlamTiming timing;
  const auto t0 = std::chrono::steady_clock::now();
  const ScanLog log = readScanLog(o);
  timing.read_s = secondsSince(t0);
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
  cmd->add_option("--out", o->out, "output folder: trajectory.tum, map.yaml + map.pgm, map.png, graph.g2o, result.json")
      ->capture_default_str();
  cmd->add_option("--params", o->params, "a JSON file with SLAM parameters (see carbench params / docs/parameters.md, localization.*)");
  cmd->add_option("--set", o->sets, "override a parameter, e.g. --set icp.max_iterations=10 (repeatable)");
  cmd->add_option("--max-lines", o->max_lines, "read only the first N lines of the log (0: all)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr (the summary still prints)");
  cmd->footer(
      "Odometry is the log's raw odometry (FLASER odom_x odom_y odom_theta; in a bag the --odom-topic pose at each\n"
      "scan's stamp, the laser mount from /tf_static) refined by scan-to-submap ICP; NaN\n"
      "ranges are dropped and counted. The trajectory has one TUM line per scan (map frame).\n"
      "Examples:\n"
      "  carbench slam ../shared/data/slam/laser_logs/intel.clf.xz --out results/slam/intel\n"
      "  carbench eval-relations results/slam/intel/trajectory.tum intel.relations\n"
      "Exit codes: 0 done, 2 bad input (malformed log line, unknown parameter).");
  commands().push_back({cmd, [o] { return runSlamCommand(*o); }});
}

struct RelationsCliOptions {
  std::string traj;
  std::string relations;
  double max_gap_s = 1.0;
};

void addEvalRelationsCommand(CLI::App& app) {
  auto o = std::make_shared<RelationsCliOptions>();
  auto* cmd = app.add_subcommand("eval-relations", "Relation-based error of a trajectory (Kuemmerle et al. 2009)");
  cmd->add_option("trajectory", o->traj, "TUM trajectory: t x y z qx qy qz qw")->required();
  cmd->add_option("relations", o->relations, "relations: t1 t2 x y z roll pitch yaw (true motion from t1 to t2)")->required();
  cmd->add_option("--max-gap", o->max_gap_s, "a relation time farther than this from trajectory poses is skipped (s)")
      ->capture_default_str();
  cmd->footer(
      "Prints the mean and std of the translational (m) and rotational (rad) error over the relations, and the\n"
      "mean squared errors. Poses at the relation times are interpolated.\n"
      "Exit codes: 0 evaluated, 2 bad input (malformed line, no relation inside the trajectory).");
  commands().push_back({cmd, [o] {
    const auto traj = slam::readTum(o->traj);
    const auto rel = slam::readRelations(o->relations);
    const auto e = slam::evaluateRelations(traj, rel, o->max_gap_s);
    if (e.used == 0) throw core::ConfigError(fmt::format("{}: no relation falls inside {}", o->relations, o->traj));
    fmt::print("relations: {} used, {} skipped\n", e.used, e.skipped);
    fmt::print("translation: mean {:.4f} m  std {:.4f} m  (mean squared {:.6f} m^2)\n", e.trans_mean_m, e.trans_std_m, e.trans_sq_mean_m2);
    fmt::print("rotation:    mean {:.4f} rad  std {:.4f} rad  (mean squared {:.6f} rad^2)\n", e.rot_mean_rad, e.rot_std_rad, e.rot_sq_mean_rad2);
    return 0;
  }});
}

}  // namespace

void addSlamCommands(CLI::App& app) {
  addPoseGraphCommand(app);
  addSlamCommand(app);
  addEvalRelationsCommand(app);
}

}  // namespace carbench::app

#include "io/bag_score.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "io/bag_recorder.h"
#include "io/ros_bag.h"
#include "planning/trajectory.h"
#include "slam/localization.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;

struct Stamped3 {
  double t;  // bag time, s
  core::Pose2 pose;
  Eigen::Quaterniond q;
};

double bagSeconds(const BagMessage& m) { return static_cast<double>(m.time_ns) * 1e-9; }

// Index of the last element with time <= t (+ a nanosecond for rounding), or -1.
template <class V, class F>
long lastAtOrBefore(const V& v, double t, F time_of) {
  auto it = std::upper_bound(v.begin(), v.end(), t + 1e-9, [&](double x, const auto& e) { return x < time_of(e); });
  return static_cast<long>(it - v.begin()) - 1;
}

}  // namespace

core::Path pathFromPoints(const std::vector<std::array<double, 4>>& p) {
  core::Path path;
  for (std::size_t i = 0; i < p.size(); ++i) {
    core::PathPoint q;
    q.x = p[i][0];
    q.y = p[i][1];
    q.yaw = p[i][2];
    q.t = p[i][3];
    if (i > 0) q.s = path.points.back().s + std::hypot(q.x - p[i - 1][0], q.y - p[i - 1][1]);
    path.points.push_back(q);
  }
  const std::size_t n = path.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(n - 1, i + 1);
    const double ds = path.points[b].s - path.points[a].s;
    const double dt = path.points[b].t - path.points[a].t;
    if (ds > 1e-9) path.points[i].kappa = core::angleDiff(path.points[b].yaw, path.points[a].yaw) / ds;
    if (dt > 1e-9) path.points[i].v = ds / dt;
  }
  return path;
}

core::Path readPathCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot read the path file", file));
  std::vector<std::array<double, 4>> pts;
  std::string line;
  int line_no = 0;
  bool has_yaw = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (!ss.eof()) {
      if (pts.empty() && line_no == 1) continue;  // a header row
      throw core::ConfigError(fmt::format("{}: line {}: expected numbers x,y[,yaw]", file, line_no));
    }
    if (v.size() < 2) throw core::ConfigError(fmt::format("{}: line {}: expected at least x,y", file, line_no));
    has_yaw = v.size() >= 3;
    pts.push_back({v[0], v[1], has_yaw ? v[2] : 0.0, 0.0});
  }
  if (pts.size() < 2) throw core::ConfigError(fmt::format("{}: a path needs at least two points", file));
  if (!has_yaw) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::size_t a = i + 1 < pts.size() ? i : i - 1;
      pts[i][2] = std::atan2(pts[a + 1][1] - pts[a][1], pts[a + 1][0] - pts[a][0]);
    }
  }
  return pathFromPoints(pts);
}

namespace {

using Commands = std::vector<std::pair<double, TwistRecord>>;  // at control-tick time

struct ReferencePath {
  core::Path path;
  std::string source;  // the bag and topic, or the file
};

// A scenario's reference (its path shifted by its start delay), scoring and criteria.
ReferencePath scenarioReference(const scenario::Scenario& ref, const std::string& source, scenario::Scenario& sc) {
  core::Path path = planning::generatePath(ref.path);
  for (auto& p : path.points) p.t += ref.controller_timing.start_delay_s;
  sc.scoring = ref.scoring;
  sc.criteria = ref.criteria;
  sc.localization = ref.localization;
  return {path, source};
}

ReferencePath pathTopicReference(const BagScoreOptions& o, const std::map<std::string, TopicInfo>& info) {
  const std::string topic = o.path_topic.empty() ? topics::kPath : o.path_topic;
  requireTopic(info, o.bag, topic, "nav_msgs/Path", "--path");
  const auto msgs = readBag(o.bag, {topic});
  const auto& rec = std::get<PathRecord>(msgs.back().payload);
  std::vector<std::array<double, 4>> pts;
  for (const auto& p : rec.poses) pts.push_back({p.position.x(), p.position.y(), yawOf(p.orientation), p.stamp});
  if (pts.size() < 2) throw core::ConfigError(fmt::format("{}: {}: the path has fewer than two poses", o.bag, topic));
  return {pathFromPoints(pts), o.bag + ":" + topic};
}

// The path from a scenario file or a CSV file; without one the scenario the bag recorded (a
// path-following run's own dense path), else the bag's path topic (curvature recomputed).
ReferencePath referencePath(const BagScoreOptions& o, const std::map<std::string, TopicInfo>& info, scenario::Scenario& sc) {
  if (o.path.empty()) {
    const core::Json j = runInfo(info, o.bag);
    const bool path_mode = o.path_topic.empty() && j.is_object() && j.contains("config") &&
                           j["config"].is_object() && j["config"].contains("path");
    if (!path_mode) return pathTopicReference(o, info);
    const std::string source = o.bag + ":" + topics::kRunInfo + " config";
    try {
      return scenarioReference(scenario::parseScenario(j["config"], source), source, sc);
    } catch (const core::ConfigError& e) {
      // A scenario naming files that are not here (a world or map relative to its own folder).
      ReferencePath fallback = pathTopicReference(o, info);
      fallback.source += fmt::format(" (the recorded scenario does not load here: {})", e.what());
      return fallback;
    }
  }
  if (fs::path(o.path).extension() == ".json") return scenarioReference(scenario::loadScenario(o.path), o.path, sc);
  return {readPathCsv(o.path), o.path};
}

// The scored window and command latency: the options, else what run_info recorded (NaN when
// neither says).
struct Window {
  double start, end, latency;
  std::int64_t seed = 0;
};

Window recordedWindow(const BagScoreOptions& o, const std::map<std::string, TopicInfo>& info) {
  Window w{o.start_s, o.end_s, o.cmd_latency_s, 0};
  const core::Json j = runInfo(info, o.bag);
  if (j.is_object()) {
    if (std::isnan(w.start) && j.contains("track_start_s")) w.start = j["track_start_s"].get<double>();
    if (std::isnan(w.end) && j.contains("track_end_s")) w.end = j["track_end_s"].get<double>();
    if (std::isnan(w.latency) && j.contains("cmd_latency_s")) w.latency = j["cmd_latency_s"].get<double>();
    if (j.contains("seed")) w.seed = j["seed"].get<std::int64_t>();
  }
  if (std::isnan(w.latency)) w.latency = 0.0;
  return w;
}

Commands readCommands(const BagScoreOptions& o, double latency) {
  Commands cmds;
  for (const auto& m : readBag(o.bag, {o.cmd_topic})) cmds.emplace_back(bagSeconds(m) - latency, std::get<TwistRecord>(m.payload));
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return cmds;
}

// The poses of a nav_msgs/Odometry or geometry_msgs/PoseWithCovarianceStamped topic, at bag time.
std::vector<Stamped3> readPoses(const std::string& bag, const std::string& topic) {
  std::vector<Stamped3> v;
  for (const auto& m : readBag(bag, {topic})) {
    if (const auto* r = std::get_if<OdometryRecord>(&m.payload)) {
      v.push_back({bagSeconds(m), planarPose(*r), r->orientation});
    } else if (const auto* p = std::get_if<PoseWithCovarianceRecord>(&m.payload)) {
      v.push_back({bagSeconds(m), {p->position.x(), p->position.y(), yawOf(p->orientation)}, p->orientation});
    }
  }
  return v;
}

// The localization pose topic the options name ("" when the estimate is the odometry topic).
std::string poseTopic(const BagScoreOptions& o, const std::map<std::string, TopicInfo>& info) {
  const char* type = "geometry_msgs/PoseWithCovarianceStamped";
  if (o.pose_topic == "none") return "";
  if (o.pose_topic != "auto") {
    requireTopic(info, o.bag, o.pose_topic, type, "--pose-topic");
    return o.pose_topic;
  }
  for (const char* t : {topics::kAmclPose, topics::kSlamPose}) {
    if (info.count(t) > 0 && info.at(t).type == type) return t;
  }
  return "";
}

// What the options and run_info left open: from the path's first stamp (else the first
// odometry) to the first zero command after the car moved (else the last message).
void completeWindow(Window& w, const std::string& bag, const core::Path& path, const std::vector<Stamped3>& odom,
                    const std::vector<Stamped3>& truth, const Commands& cmds) {
  if (std::isnan(w.start)) w.start = !path.points.empty() && path.points.front().t > 0 ? path.points.front().t : odom.front().t;
  if (std::isnan(w.end)) {
    w.end = std::max(odom.back().t, truth.empty() ? 0.0 : truth.back().t);
    bool moving = false;
    for (const auto& [t, c] : cmds) {
      if (t < w.start - 1e-9) continue;
      const bool zero = c.linear.x() == 0.0 && c.angular.z() == 0.0;
      if (!zero) moving = true;
      if (moving && zero) {
        w.end = t - 1e-6;  // the stop command itself is not part of the tracked run
        break;
      }
    }
  }
  if (!(w.end > w.start)) throw core::ConfigError(fmt::format("{}: empty scoring window [{:.3f}, {:.3f}] s", bag, w.start, w.end));
}

// Sample times: the truth messages in the window, else a grid at the scoring rate.
std::vector<double> sampleTimes(const Window& w, const std::vector<Stamped3>& truth, bool have_truth, double rate_hz) {
  std::vector<double> times;
  if (have_truth) {
    for (const auto& s : truth) {
      if (s.t >= w.start - 1e-9 && s.t <= w.end + 1e-9) times.push_back(s.t);
    }
  } else {
    const double dt = 1.0 / rate_hz;
    for (std::int64_t k = 0; w.start + k * dt <= w.end + 1e-9; ++k) times.push_back(w.start + k * dt);
  }
  return times;
}

// At each time: the latest truth (the odometry without a truth topic), estimate and command.
std::vector<scenario::Sample> samplesAt(const std::vector<double>& times, const std::vector<Stamped3>& odom,
                                        const std::vector<Stamped3>& ref, const Commands& cmds) {
  std::vector<scenario::Sample> samples;
  for (double t : times) {
    const long ie = lastAtOrBefore(odom, t, [](const Stamped3& s) { return s.t; });
    const long it = lastAtOrBefore(ref, t, [](const Stamped3& s) { return s.t; });
    if (ie < 0 || it < 0) continue;
    scenario::Sample s;
    s.t = t;
    s.truth = ref[static_cast<std::size_t>(it)].pose;
    s.truth_q = ref[static_cast<std::size_t>(it)].q;
    s.estimate = odom[static_cast<std::size_t>(ie)].pose;
    const long ic = lastAtOrBefore(cmds, t, [](const auto& c) { return c.first; });
    if (ic >= 0) {
      s.cmd_v = cmds[static_cast<std::size_t>(ic)].second.linear.x();
      s.cmd_omega = cmds[static_cast<std::size_t>(ic)].second.angular.z();
    }
    samples.push_back(s);
  }
  return samples;
}

// The commands of the window, up to one sample period past its end.
std::vector<scenario::CommandSample> commandsIn(const Window& w, const Commands& cmds, double sample_period) {
  std::vector<scenario::CommandSample> commands;
  for (const auto& [t, c] : cmds) {
    if (t >= w.start - 1e-9 && t < w.end + sample_period - 1e-9) commands.push_back({t, c.linear.x(), c.angular.z()});
  }
  return commands;
}

// The amcl_* metrics of the samples (map-frame estimates from /amcl_pose) with the convergence
// threshold of the AMCL configuration scored against, when it is one.
void addAmclMetrics(const scenario::Scenario& sc, const std::vector<scenario::Sample>& samples, scenario::MetricMap& m) {
  if (!sc.localization.is_object() || sc.localization.value("type", "none") != "amcl") return;
  std::vector<slam::LocalizationSample> loc;
  for (const auto& s : samples) loc.push_back({s.t, s.truth, s.estimate});
  const double converged_m = sc.localization.value("converged_position_m", slam::AmclBackendParams{}.converged_position_m);
  std::map<std::string, double> amcl;
  slam::addAmclMetrics(loc, converged_m, &amcl);
  for (const auto& [k, v] : amcl) m[k] = v;
}

// Metrics (without those a bag cannot show), trajectory and criteria, as a run would have them.
void scoreSamples(const scenario::Scenario& sc, const std::vector<scenario::Sample>& samples,
                  const std::vector<scenario::CommandSample>& commands, bool amcl, scenario::RunResult& r) {
  std::vector<scenario::SampleErrors> errors;
  r.metrics = scenario::computeMetrics(r.path, samples, commands, sc.scoring, &errors);
  for (const char* unobservable : {"collisions", "saturation_fraction"}) r.metrics.erase(unobservable);
  if (amcl) addAmclMetrics(sc, samples, r.metrics);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const auto& e = errors[i];
    r.trajectory.push_back({s.t, s.truth, s.estimate, e.reference, s.cmd_v, s.cmd_omega, e.lateral, e.yaw});
  }
  r.criteria = scenario::evaluateCriteria(sc.criteria, r.metrics, true);
  r.pass = true;
  for (const auto& c : r.criteria) r.pass = r.pass && c.pass;
}

}  // namespace

BagScore scoreBag(const BagScoreOptions& o) {
  const auto info = bagTopics(o.bag);
  requireTopic(info, o.bag, o.odom_topic, "nav_msgs/Odometry", "--odom-topic");
  requireTopic(info, o.bag, o.cmd_topic, "geometry_msgs/Twist", "--cmd-topic");
  const bool have_truth = info.count(o.truth_topic) > 0 && o.truth_topic != o.odom_topic;
  if (have_truth) requireTopic(info, o.bag, o.truth_topic, "nav_msgs/Odometry", "--truth-topic");

  BagScore out;
  out.truth_from_odometry = !have_truth;
  scenario::Scenario& sc = out.scenario;
  sc.name = fs::path(o.bag).stem().string();
  sc.source = o.bag;
  const ReferencePath ref = referencePath(o, info, sc);
  Window w = recordedWindow(o, info);
  const Commands cmds = readCommands(o, w.latency);
  const std::string pose_topic = poseTopic(o, info);
  const std::string estimate_topic = pose_topic.empty() ? o.odom_topic : pose_topic;
  const std::vector<Stamped3> odom = readPoses(o.bag, estimate_topic);
  const std::vector<Stamped3> truth = have_truth ? readPoses(o.bag, o.truth_topic) : std::vector<Stamped3>{};
  if (odom.empty()) throw core::ConfigError(fmt::format("{}: {}: no messages", o.bag, estimate_topic));
  completeWindow(w, o.bag, ref.path, odom, truth, cmds);

  const std::vector<double> times = sampleTimes(w, truth, have_truth, sc.scoring.sample_rate_hz);
  const std::vector<scenario::Sample> samples = samplesAt(times, odom, have_truth ? truth : odom, cmds);
  scenario::RunResult& r = out.result;
  r.scenario = sc.name;
  r.seed = w.seed;
  r.path = ref.path;
  r.sim_time_s = std::max(odom.back().t, cmds.empty() ? 0.0 : cmds.back().first);
  const bool amcl = pose_topic == topics::kAmclPose && have_truth;
  scoreSamples(sc, samples, commandsIn(w, cmds, 1.0 / sc.scoring.sample_rate_hz), amcl, r);

  sc.resolved = core::Json{{"bag", o.bag},
                           {"path", ref.source},
                           {"odom_topic", o.odom_topic},
                           {"estimate_topic", estimate_topic},
                           {"cmd_topic", o.cmd_topic},
                           {"truth_topic", have_truth ? o.truth_topic : o.odom_topic},
                           {"window_s", {w.start, w.end}},
                           {"cmd_latency_s", w.latency},
                           {"scoring", core::toJson(sc.scoring)}};
  return out;
}

}  // namespace carbench::io

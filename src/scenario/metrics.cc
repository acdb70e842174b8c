#include "scenario/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/angles.h"
#include "core/path_geometry.h"

namespace carbench::scenario {

double quaternionAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond rel = a.conjugate() * b;
  return 2.0 * std::atan2(rel.vec().norm(), std::abs(rel.w()));
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size()));
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double ss = 0.0;
  for (double x : v) ss += x * x;
  return std::sqrt(ss / static_cast<double>(v.size()));
}

SampleErrors PathFollower::errors(const Sample& s) {
  SampleErrors e;
  if (path_.empty()) return e;
  const auto p = core::projectOntoPath(path_, s.truth.x, s.truth.y, hint_, back_, ahead_);
  hint_ = p.segment;
  const auto pe = core::projectOntoPath(path_, s.estimate.x, s.estimate.y, hint_est_, back_, ahead_);
  hint_est_ = pe.segment;
  e.lateral = p.lateral;
  e.lateral_est = pe.lateral;
  e.yaw = quaternionAngle(Eigen::Quaterniond(Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ())), s.truth_q);
  e.ref_omega = s.cmd_v * p.kappa;
  e.s = p.s;
  e.reference = {p.x, p.y, p.yaw};
  return e;
}

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> names = {
      "lateral_rms_m",       "lateral_max_m",          "lateral_rms_est_m",     "yaw_rms_rad",
      "yaw_max_rad",         "cmd_jitter_std_rad_s",   "cmd_jitter_excess_rad_s", "cmd_rate_rms_rad_s2",
      "est_position_rms_m",  "est_yaw_rms_rad",        "completed",             "duration_s",
      "collisions",          "saturation_fraction",    "progress_m",            "est_yaw_final_rad",
      "cmd_dropped_fraction", "cmd_age_mean_s"};
  return names;
}

const std::vector<std::string>& navMetricNames() {
  static const std::vector<std::string> names = {
      "nav_success",   "nav_collision", "nav_timeout",            "nav_stuck",     "nav_no_path",     "nav_recoveries",
      "nav_time_s",    "nav_score_2ot", "nav_score_4ot", "nav_reference_length_m", "path_length_m", "min_clearance_m"};
  return names;
}

MetricMap computeMetrics(const core::Path& path, const std::vector<Sample>& samples,
                         const std::vector<CommandSample>& commands, const ScoringParams& params,
                         std::vector<SampleErrors>* per_sample) {
  PathFollower follower(path, params.window_back, params.window_ahead);
  std::vector<double> lat, lat_est, yaw, omega, excess, est_pos, est_yaw;
  double lat_max = 0.0, yaw_max = 0.0, progress = 0.0;
  int saturated = 0, collisions = 0;
  bool in_contact = false, completed = false;
  for (const auto& s : samples) {
    const SampleErrors e = follower.errors(s);
    if (per_sample != nullptr) per_sample->push_back(e);
    lat.push_back(e.lateral);
    lat_est.push_back(e.lateral_est);
    yaw.push_back(e.yaw);
    lat_max = std::max(lat_max, std::abs(e.lateral));
    yaw_max = std::max(yaw_max, e.yaw);
    omega.push_back(s.cmd_omega);
    excess.push_back(s.cmd_omega - e.ref_omega);
    est_pos.push_back(std::hypot(s.estimate.x - s.truth.x, s.estimate.y - s.truth.y));
    est_yaw.push_back(core::angleDiff(s.estimate.yaw, s.truth.yaw));
    saturated += s.saturated ? 1 : 0;
    // A collision is the start of a period of contact with an obstacle: counted at the physics
    // rate when the simulator says (contact_starts), else from the samples.
    collisions += std::max(s.contact_starts, s.obstacle_contacts > 0 && !in_contact ? 1 : 0);
    in_contact = s.obstacle_contacts > 0;
    progress = std::max(progress, e.s);
    if (!path.empty() && std::hypot(s.truth.x - path.points.back().x, s.truth.y - path.points.back().y) <=
                             params.completion_tolerance_m &&
        e.s >= path.length() - 2 * params.completion_tolerance_m) {
      completed = true;
    }
  }
  std::vector<double> rate;
  for (std::size_t i = 1; i < commands.size(); ++i) {
    const double dt = commands[i].t - commands[i - 1].t;
    if (dt > 0.0) rate.push_back((commands[i].omega - commands[i - 1].omega) / dt);
  }
  MetricMap m;
  m["lateral_rms_m"] = rms(lat);
  m["lateral_max_m"] = lat_max;
  m["lateral_rms_est_m"] = rms(lat_est);
  m["yaw_rms_rad"] = rms(yaw);
  m["yaw_max_rad"] = yaw_max;
  m["cmd_jitter_std_rad_s"] = stddev(omega);
  m["cmd_jitter_excess_rad_s"] = stddev(excess);
  m["cmd_rate_rms_rad_s2"] = rms(rate);
  m["est_position_rms_m"] = rms(est_pos);
  m["est_yaw_rms_rad"] = rms(est_yaw);
  m["completed"] = completed ? 1.0 : 0.0;
  m["duration_s"] = samples.empty() ? 0.0 : samples.back().t - samples.front().t;
  m["collisions"] = collisions;
  m["saturation_fraction"] = samples.empty() ? 0.0 : static_cast<double>(saturated) / static_cast<double>(samples.size());
  m["progress_m"] = progress;
  m["est_yaw_final_rad"] = est_yaw.empty() ? 0.0 : std::abs(est_yaw.back());
  return m;
}

}  // namespace carbench::scenario

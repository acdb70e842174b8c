#include "slam/localization.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.h"
#include "core/map_io.h"
#include "slam/trajectory_metrics.h"

namespace carbench::slam {

LocalizationSpec readLocalizationSpec(const core::Json* object, const std::string& source) {
  if (object != nullptr && !object->is_object()) throw core::ConfigError(fmt::format("{}: localization must be an object", source));
  LocalizationSpec spec = core::readParams<LocalizationSpec>(object, source, "localization.");
  if (spec.amcl.min_particles > spec.amcl.max_particles) {
    throw core::ConfigError(fmt::format("{}: localization.amcl.min_particles exceeds max_particles", source));
  }
  if (!spec.map_file.empty()) {
    namespace fs = std::filesystem;
    fs::path map = spec.map_file;
    if (map.is_relative() && !fs::exists(map)) map = fs::path(source).parent_path() / map;
    if (!fs::exists(map)) {
      throw core::ConfigError(fmt::format("{}: localization.map_file: {} does not exist", source, spec.map_file));
    }
    spec.map_file = map.string();
    try {
      (void)core::readMapYaml(spec.map_file);  // validates the YAML and its image now
    } catch (const core::ConfigError& e) {
      throw core::ConfigError(fmt::format("{}: localization.map_file: {}", source, e.what()));
    }
  }
  return spec;
}

LocalizationStage::LocalizationStage(const LocalizationSpec& spec, const core::OccupancyGrid* known_map, std::uint64_t seed,
                                     const core::Pose2& start, const core::Pose2& laser_mount)
    : spec_(spec) {
  if (spec.type == "slam") {
    slam_ = std::make_unique<LidarSlam>(spec.slam);
    slam_->setLaserMount(laser_mount);
  } else if (spec.type == "amcl") {
    if (known_map == nullptr) throw core::ConfigError("localization.type amcl needs a known map");
    amcl_ = std::make_unique<Amcl>(*known_map, spec.amcl, seed);
    amcl_->setLaserMount(laser_mount);
    const core::Pose2 given{start.x + spec.initial_error_x_m, start.y + spec.initial_error_y_m,
                            core::wrapAngle(start.yaw + spec.initial_error_yaw_rad)};
    amcl_->initialize(given);
    // Until the first update, map -> odom places the odometry at the given initial pose.
    map_to_odom_ = given.compose(start.inverse());
  }
}

LocalizationStage::~LocalizationStage() = default;

void LocalizationStage::onOdometry(const core::Odometry& odom) {
  history_.push_back(odom);
  while (history_.size() > 2 && history_.back().stamp - history_.front().stamp > 3.0) history_.pop_front();
}

bool LocalizationStage::odomAt(double t, core::Odometry* out) const {
  if (history_.empty()) return false;
  if (t <= history_.front().stamp) {
    *out = history_.front();
    return true;
  }
  for (std::size_t i = 1; i < history_.size(); ++i) {
    if (history_[i].stamp >= t) {
      const auto& a = history_[i - 1];
      const auto& b = history_[i];
      const double u = b.stamp > a.stamp ? (t - a.stamp) / (b.stamp - a.stamp) : 1.0;
      *out = b;
      out->stamp = t;
      out->pose = {a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
                   core::wrapAngle(a.pose.yaw + u * core::angleDiff(b.pose.yaw, a.pose.yaw))};
      return true;
    }
  }
  *out = history_.back();  // the scan is newer than the last estimate: extrapolate nothing
  return true;
}

void LocalizationStage::onScan(const core::LaserScan& scan) {
  core::Odometry o;
  if (!odomAt(scan.stamp, &o)) return;
  if (slam_) {
    slam_->addScan(scan, o.pose, o.linear_x, o.angular_z);
    map_to_odom_ = slam_->mapToOdom();
  } else if (amcl_) {
    amcl_->update(o.pose, scan);
    map_to_odom_ = amcl_->mapToOdom();
  }
}

void LocalizationStage::finish() {
  if (slam_) {
    slam_->finish();
    map_to_odom_ = slam_->mapToOdom();
  }
}

const std::vector<std::string>& localizationMetricNames() {
  static const std::vector<std::string> names = {"ate_rmse_m",          "rpe_trans_rmse_m",       "rpe_rot_rmse_rad",
                                                 "loop_closures",       "loop_closure_precision", "map_iou",
                                                 "amcl_position_rms_m", "amcl_yaw_rms_rad",       "amcl_converged_s"};
  return names;
}

std::map<std::string, double> localizationMetrics(const LocalizationStage& stage, const std::vector<LocalizationSample>& samples,
                                                  const core::OccupancyGrid* truth_map) {
  std::map<std::string, double> m;
  std::vector<core::Pose2> est, truth;
  for (const auto& s : samples) {
    est.push_back(s.estimate);
    truth.push_back(s.truth);
  }
  if (const LidarSlam* slam = stage.slam()) {
    // The SLAM trajectory as optimized at the end (per scan), against the truth at those times.
    std::vector<StampedPose> truth_traj;
    for (const auto& s : samples) truth_traj.push_back({s.t, s.truth});
    std::vector<core::Pose2> e2, t2;
    for (const auto& p : slam->trajectory()) {
      core::Pose2 tp;
      if (!interpolatePose(truth_traj, p.t, &tp, 0.5)) continue;
      e2.push_back(p.pose);
      t2.push_back(tp);
    }
    m["ate_rmse_m"] = ateRmse(e2, t2);
    const RpeResult rpe = relativePoseError(e2, t2, 1.0);
    m["rpe_trans_rmse_m"] = rpe.trans_rmse_m;
    m["rpe_rot_rmse_rad"] = rpe.rot_rmse_rad;
    int good = 0, total = 0;
    for (const auto& l : slam->loops()) {
      core::Pose2 a, b;
      if (!interpolatePose(truth_traj, slam->keyframes()[l.from].stamp, &a, 0.5) ||
          !interpolatePose(truth_traj, slam->keyframes()[l.to].stamp, &b, 0.5)) {
        continue;
      }
      ++total;
      good += std::hypot(a.x - b.x, a.y - b.y) <= stage.spec().loop_true_distance_m ? 1 : 0;
    }
    m["loop_closures"] = static_cast<double>(slam->loops().size());
    m["loop_closure_precision"] = total == 0 ? 1.0 : static_cast<double>(good) / total;
    if (truth_map != nullptr) m["map_iou"] = mapIou(slam->buildMap(*truth_map), *truth_map);
  } else if (stage.amcl() != nullptr) {
    m["ate_rmse_m"] = ateRmse(est, truth);
    const RpeResult rpe = relativePoseError(est, truth, 1.0);
    m["rpe_trans_rmse_m"] = rpe.trans_rmse_m;
    m["rpe_rot_rmse_rad"] = rpe.rot_rmse_rad;
    std::size_t first = samples.size();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (std::hypot(est[i].x - truth[i].x, est[i].y - truth[i].y) < stage.spec().converged_position_m) {
        first = i;
        break;
      }
    }
    const double t0 = samples.empty() ? 0.0 : samples.front().t;
    const double t_end = samples.empty() ? 0.0 : samples.back().t;
    m["amcl_converged_s"] = first < samples.size() ? samples[first].t - t0 : t_end - t0 + 1.0;
    double sp = 0.0, sy = 0.0;
    int n = 0;
    for (std::size_t i = first; i < samples.size(); ++i) {
      sp += (est[i].x - truth[i].x) * (est[i].x - truth[i].x) + (est[i].y - truth[i].y) * (est[i].y - truth[i].y);
      const double dy = core::angleDiff(est[i].yaw, truth[i].yaw);
      sy += dy * dy;
      ++n;
    }
    m["amcl_position_rms_m"] = n > 0 ? std::sqrt(sp / n) : 1e9;
    m["amcl_yaw_rms_rad"] = n > 0 ? std::sqrt(sy / n) : 1e9;
  }
  return m;
}

}  // namespace carbench::slam

#include "slam/localization.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "slam/trajectory_metrics.h"

namespace carbench::slam {

namespace {

// The map a map_server YAML names, relative to the scenario file when not found as given.
std::string resolveMapFile(const std::string& map_file, const std::string& source) {
  namespace fs = std::filesystem;
  fs::path map = map_file;
  if (map.is_relative() && !core::pathExists(map)) map = fs::path(source).parent_path() / map;
  if (!core::pathExists(map)) throw core::ConfigError(fmt::format("{}: localization.map_file: {} does not exist", source, map_file));
  try {
    (void)core::readMapYaml(map.string());  // validates the YAML and its image now
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(fmt::format("{}: localization.map_file: {}", source, e.what()));
  }
  return map.string();
}

AmclBackendParams readAmclParams(const core::Json* object, const std::string& source, const std::string& prefix) {
  auto params = core::readComponentParams<AmclBackendParams>(object, source, prefix);
  if (!params.map_file.empty()) params.map_file = resolveMapFile(params.map_file, source);
  return params;
}

// ATE and RPE (1 m) of matched estimate / truth poses.
void addTrajectoryErrors(const std::vector<core::Pose2>& est, const std::vector<core::Pose2>& truth,
                         std::map<std::string, double>* m) {
  (*m)["ate_rmse_m"] = ateRmse(est, truth);
  const RpeResult rpe = relativePoseError(est, truth, 1.0);
  (*m)["rpe_trans_rmse_m"] = rpe.trans_rmse_m;
  (*m)["rpe_rot_rmse_rad"] = rpe.rot_rmse_rad;
}

class NoLocalization : public LocalizationBackend {
 public:
  explicit NoLocalization(const NoLocalizationParams&) {}
  void update(const core::LaserScan&, const core::Odometry&) override {}
  core::Pose2 mapToOdom() const override { return {}; }
  void addMetrics(const std::vector<LocalizationSample>&, const core::OccupancyGrid*, std::map<std::string, double>*) const override {}
};

class SlamBackend : public LocalizationBackend {
 public:
  SlamBackend(const SlamBackendParams& params, const LocalizationInputs& in) : params_(params), slam_(params.slam) {
    slam_.setLaserMount(in.laser_mount);
  }
  void update(const core::LaserScan& scan, const core::Odometry& o) override { slam_.addScan(scan, o.pose, o.linear_x, o.angular_z); }
  void finish() override { slam_.finish(); }
  core::Pose2 mapToOdom() const override { return slam_.mapToOdom(); }
  Eigen::Matrix3d poseCovariance() const override {
    const double m2 = params_.slam.odom_sigma_m * params_.slam.odom_sigma_m;
    return Eigen::Vector3d(m2, m2, params_.slam.odom_sigma_rad * params_.slam.odom_sigma_rad).asDiagonal();
  }
  core::OccupancyGrid map() const override { return slam_.initialized() ? slam_.buildMap() : core::OccupancyGrid{}; }

  // The SLAM trajectory as optimized at the end (per scan) against the truth at those times;
  // loop closures; the map against the truth.
  void addMetrics(const std::vector<LocalizationSample>& samples, const core::OccupancyGrid* truth_map,
                  std::map<std::string, double>* m) const override {
    std::vector<StampedPose> truth_traj;
    for (const auto& s : samples) truth_traj.push_back({s.t, s.truth});
    std::vector<core::Pose2> est, truth;
    for (const auto& p : slam_.trajectory()) {
      core::Pose2 tp;
      if (!interpolatePose(truth_traj, p.t, &tp, 0.5)) continue;
      est.push_back(p.pose);
      truth.push_back(tp);
    }
    addTrajectoryErrors(est, truth, m);
    addLoopMetrics(truth_traj, m);
    if (truth_map != nullptr) (*m)["map_iou"] = mapIou(slam_.buildMap(*truth_map), *truth_map);
  }

 private:
  void addLoopMetrics(const std::vector<StampedPose>& truth_traj, std::map<std::string, double>* m) const {
    int good = 0, total = 0;
    for (const auto& l : slam_.loops()) {
      core::Pose2 a, b;
      if (!interpolatePose(truth_traj, slam_.keyframes()[l.from].stamp, &a, 0.5) ||
          !interpolatePose(truth_traj, slam_.keyframes()[l.to].stamp, &b, 0.5)) {
        continue;
      }
      ++total;
      good += std::hypot(a.x - b.x, a.y - b.y) <= params_.loop_true_distance_m ? 1 : 0;
    }
    (*m)["loop_closures"] = static_cast<double>(slam_.loops().size());
    (*m)["loop_closure_precision"] = total == 0 ? 1.0 : static_cast<double>(good) / total;
  }

  SlamBackendParams params_;
  LidarSlam slam_;
};

class AmclBackend : public LocalizationBackend {
 public:
  AmclBackend(const AmclBackendParams& params, const LocalizationInputs& in)
      : params_(params), amcl_(knownMap(params, in), params.amcl, in.seed) {
    amcl_.setLaserMount(in.laser_mount);
    const core::Pose2 given{in.start.x + params.initial_error_x_m, in.start.y + params.initial_error_y_m,
                            core::wrapAngle(in.start.yaw + params.initial_error_yaw_rad)};
    amcl_.initialize(given);
    // Until the first update, map -> odom places the odometry at the given initial pose.
    map_to_odom_ = given.compose(in.start.inverse());
  }
  void update(const core::LaserScan& scan, const core::Odometry& o) override {
    amcl_.update(o.pose, scan);
    map_to_odom_ = amcl_.mapToOdom();
  }
  core::Pose2 mapToOdom() const override { return map_to_odom_; }

  // ATE / RPE of the map-frame estimate, when it converged, and the errors from then on.
  void addMetrics(const std::vector<LocalizationSample>& samples, const core::OccupancyGrid*,
                  std::map<std::string, double>* m) const override {
    addAmclMetrics(samples, params_.converged_position_m, m);
  }
  Eigen::Matrix3d poseCovariance() const override { return amcl_.covariance(); }
  core::OccupancyGrid map() const override { return amcl_.map(); }

 private:
  // The map_file's map, else the world's ground truth.
  static core::OccupancyGrid knownMap(const AmclBackendParams& params, const LocalizationInputs& in) {
    if (!params.map_file.empty()) return core::readMapYaml(params.map_file);
    if (in.truth_map == nullptr) throw core::ConfigError("localization.type amcl needs a known map");
    return *in.truth_map;
  }

  AmclBackendParams params_;
  Amcl amcl_;
  core::Pose2 map_to_odom_;
};

}  // namespace

const LocalizationTable& localizationTable() {
  static const LocalizationTable table("localization", "none", {
      LocalizationTable::row<NoLocalization, NoLocalizationParams>("none", "no localization stage: the stack runs in the odom frame"),
      LocalizationTable::row<SlamBackend, SlamBackendParams>("slam", "lidar SLAM while driving: scan matching, loop closure, pose graph"),
      LocalizationTable::row<AmclBackend, AmclBackendParams>(
          "amcl", "AMCL on a known map (map_file, or the world's ground truth)",
          {.read = &readAmclParams}),
  });
  return table;
}

LocalizationStage::LocalizationStage(const core::Json& component, const std::string& source, const LocalizationInputs& inputs)
    : backend_(localizationTable().make(&component, source, "localization.", inputs)), map_to_odom_(backend_->mapToOdom()) {}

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
  backend_->update(scan, o);
  map_to_odom_ = backend_->mapToOdom();
}

void LocalizationStage::finish() {
  backend_->finish();
  map_to_odom_ = backend_->mapToOdom();
}

const std::vector<std::string>& localizationMetricNames() {
  static const std::vector<std::string> names = {"ate_rmse_m",          "rpe_trans_rmse_m",       "rpe_rot_rmse_rad",
                                                 "loop_closures",       "loop_closure_precision", "map_iou",
                                                 "amcl_position_rms_m", "amcl_yaw_rms_rad",       "amcl_converged_s"};
  return names;
}

void addAmclMetrics(const std::vector<LocalizationSample>& samples, double converged_position_m,
                    std::map<std::string, double>* m) {
  std::vector<core::Pose2> est, truth;
  for (const auto& s : samples) {
    est.push_back(s.estimate);
    truth.push_back(s.truth);
  }
  addTrajectoryErrors(est, truth, m);
  std::size_t first = samples.size();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (std::hypot(est[i].x - truth[i].x, est[i].y - truth[i].y) < converged_position_m) {
      first = i;
      break;
    }
  }
  const double t0 = samples.empty() ? 0.0 : samples.front().t;
  const double t_end = samples.empty() ? 0.0 : samples.back().t;
  (*m)["amcl_converged_s"] = first < samples.size() ? samples[first].t - t0 : t_end - t0 + 1.0;
  double sp = 0.0, sy = 0.0;
  int n = 0;
  for (std::size_t i = first; i < samples.size(); ++i) {
    sp += (est[i].x - truth[i].x) * (est[i].x - truth[i].x) + (est[i].y - truth[i].y) * (est[i].y - truth[i].y);
    const double dy = core::angleDiff(est[i].yaw, truth[i].yaw);
    sy += dy * dy;
    ++n;
  }
  (*m)["amcl_position_rms_m"] = n > 0 ? std::sqrt(sp / n) : 1e9;
  (*m)["amcl_yaw_rms_rad"] = n > 0 ? std::sqrt(sy / n) : 1e9;
}

std::map<std::string, double> localizationMetrics(const LocalizationStage& stage, const std::vector<LocalizationSample>& samples,
                                                  const core::OccupancyGrid* truth_map) {
  std::map<std::string, double> m;
  stage.backend().addMetrics(samples, truth_map, &m);
  return m;
}

}  // namespace carbench::slam

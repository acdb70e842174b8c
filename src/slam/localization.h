// The localization stage of the robot stack: a back end from localizationTable() (SLAM or AMCL,
// chosen by the scenario's "localization" object, its keys written next to "type"), fed with
// delivered scans and the estimator's odometry, publishing map -> odom. Also the SLAM / AMCL
// metrics as pure functions of sampled poses.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/params.h"
#include "core/registry.h"
#include "core/sliding_queue.h"
#include "slam/amcl.h"
#include "slam/lidar_slam.h"

namespace carbench::slam {

struct LocalizationSample {
  double t = 0.0;
  core::Pose2 truth;
  core::Pose2 estimate;  // map frame
};

// What every back end is built with besides its parameters.
struct LocalizationInputs {
  const core::OccupancyGrid* truth_map = nullptr;  // the world's ground truth (AMCL's map without map_file)
  std::uint64_t seed = 0;
  core::Pose2 start;        // the true start pose
  core::Pose2 laser_mount;  // the laser's pose on base_link
};

// A localization back end (localization.type): fed with scans and the odometry at each scan's
// stamp, it publishes map -> odom and scores itself.
class LocalizationBackend {
 public:
  virtual ~LocalizationBackend() = default;
  virtual void update(const core::LaserScan& scan, const core::Odometry& odom_at_scan) = 0;
  virtual void finish() {}
  virtual core::Pose2 mapToOdom() const = 0;
  // x, y, yaw covariance of its map-frame pose (m^2, rad^2): AMCL's particle covariance at its
  // last update; SLAM keeps no marginals and reports its scan-matching edge's std devs
  // (slam.odom_sigma_m, odom_sigma_rad); zero without a stage.
  virtual Eigen::Matrix3d poseCovariance() const { return Eigen::Matrix3d::Zero(); }
  // The map it localizes on (AMCL's known map) or builds (SLAM, as of now); width 0: none.
  virtual core::OccupancyGrid map() const { return {}; }
  // Its metrics from the scorer's samples (estimate in the map frame) and the truth map.
  virtual void addMetrics(const std::vector<LocalizationSample>& samples, const core::OccupancyGrid* truth_map,
                          std::map<std::string, double>* metrics) const = 0;
};

// localization.type "none": no localization stage (map -> odom stays identity).
struct NoLocalizationParams {
  template <class V>
  void visit(V&) {}
};

// localization.type "slam": lidar SLAM while driving.
struct SlamBackendParams {
  double loop_true_distance_m = 0.5;
  SlamParams slam;
  template <class V>
  void visit(V& v) {
    v.num("loop_true_distance_m", loop_true_distance_m, {.unit = "m", .min = 0.0, .max = 100, .doc = "a loop closure is true when its two true poses are this close (loop_closure_precision)"});
    slam.visit(v);
  }
};

// localization.type "amcl": AMCL on a known map, started from a given (possibly wrong) pose.
struct AmclBackendParams {
  double initial_error_x_m = 0.0;
  double initial_error_y_m = 0.0;
  double initial_error_yaw_rad = 0.0;
  double converged_position_m = 0.1;
  std::string map_file;
  AmclParams amcl;
  template <class V>
  void visit(V& v) {
    v.num("initial_error_x_m", initial_error_x_m, {.unit = "m", .min = -10, .max = 10, .doc = "the initial pose given is off the true start by this along x"});
    v.num("initial_error_y_m", initial_error_y_m, {.unit = "m", .min = -10, .max = 10, .doc = "... along y"});
    v.num("initial_error_yaw_rad", initial_error_yaw_rad, {.unit = "rad", .min = -3.2, .max = 3.2, .doc = "... in yaw"});
    v.num("converged_position_m", converged_position_m, {.unit = "m", .min = 0.001, .max = 10, .doc = "converged once the position error drops below this (amcl_converged_s)"});
    v.text("map_file", map_file, "the known map as a map_server YAML (e.g. DIR/map.yaml of `carbench slam`, or `carbench map export`), relative to the scenario file; empty: the world's ground-truth map");
    amcl.visit(v);
  }
  void validate(const core::ParamCheck& check) const {
    check.notAbove("min_particles", amcl.min_particles, "max_particles", amcl.max_particles);
  }
};

// The back ends, one row each; "none" (the default) builds no stage.
using LocalizationTable = core::ComponentTable<LocalizationBackend, const LocalizationInputs&>;
const LocalizationTable& localizationTable();

// The stage the runner drives: keeps the recent odometry to place each scan, and the back end
// that `component` ({"type": "slam" | "amcl", ...}, validated by the table) names.
class LocalizationStage {
 public:
  LocalizationStage(const core::Json& component, const std::string& source, const LocalizationInputs& inputs);
  ~LocalizationStage();

  // Every published estimator output (odom frame), in time order.
  void onOdometry(const core::Odometry& odom);
  void onScan(const core::LaserScan& scan);
  void finish();

  core::Pose2 mapToOdom() const { return map_to_odom_; }
  // The map-frame pose of base_link: map -> odom composed with the odometry pose (odom frame).
  core::Pose2 mapPose(const core::Pose2& odom_pose) const { return map_to_odom_.compose(odom_pose); }
  Eigen::Matrix3d poseCovariance() const { return backend_->poseCovariance(); }
  core::OccupancyGrid map() const { return backend_->map(); }
  const LocalizationBackend& backend() const { return *backend_; }

 private:
  bool odomAt(double t, core::Odometry* out) const;
  std::unique_ptr<LocalizationBackend> backend_;
  core::SlidingQueue<core::Odometry> history_;
  core::Pose2 map_to_odom_;
};

// ate_rmse_m, rpe_trans_rmse_m, rpe_rot_rmse_rad, and for SLAM loop_closures,
// loop_closure_precision (1 when there is none), map_iou (when `truth_map`), for AMCL
// amcl_position_rms_m, amcl_yaw_rms_rad (after convergence) and amcl_converged_s (the run's
// duration + 1 when it never converged).
// The names localizationMetrics() can produce (scenario criteria may name them).
const std::vector<std::string>& localizationMetricNames();

// The AMCL metrics of sampled map-frame poses (the "amcl" back end's, and `carbench score`'s on a
// bag with /amcl_pose): ate_rmse_m, rpe_trans_rmse_m, rpe_rot_rmse_rad, amcl_converged_s (first
// sample closer than `converged_position_m`), amcl_position_rms_m and amcl_yaw_rms_rad from then on.
void addAmclMetrics(const std::vector<LocalizationSample>& samples, double converged_position_m,
                    std::map<std::string, double>* metrics);

std::map<std::string, double> localizationMetrics(const LocalizationStage& stage, const std::vector<LocalizationSample>& samples,
                                                  const core::OccupancyGrid* truth_map);

}  // namespace carbench::slam

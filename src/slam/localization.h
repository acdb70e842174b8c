// The localization stage of the robot stack: SLAM or AMCL (one at a time, chosen by the
// scenario's "localization" object), fed with delivered scans and the estimator's odometry,
// publishing map -> odom. Also the SLAM / AMCL metrics as pure functions of sampled poses.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/params.h"
#include "slam/amcl.h"
#include "slam/lidar_slam.h"

namespace carbench::slam {

struct LocalizationSpec {
  std::string type = "none";
  bool use_for_control = false;
  double initial_error_x_m = 0.0;
  double initial_error_y_m = 0.0;
  double initial_error_yaw_rad = 0.0;
  double converged_position_m = 0.1;
  double loop_true_distance_m = 0.5;
  std::string map_file;
  SlamParams slam;
  AmclParams amcl;
  template <class V>
  void visit(V& v) {
    v.choice("type", type, {"none", "slam", "amcl"}, "localization stage: none, slam (map while driving) or amcl (known map: the world's ground truth)");
    v.flag("use_for_control", use_for_control, "the controller runs on the map-frame pose (map -> odom applied to the estimator's pose)");
    v.num("initial_error_x_m", initial_error_x_m, {.unit = "m", .min = -10, .max = 10, .doc = "AMCL: the initial pose given is off the true start by this along x"});
    v.num("initial_error_y_m", initial_error_y_m, {.unit = "m", .min = -10, .max = 10, .doc = "AMCL: ... along y"});
    v.num("initial_error_yaw_rad", initial_error_yaw_rad, {.unit = "rad", .min = -3.2, .max = 3.2, .doc = "AMCL: ... in yaw"});
    v.num("converged_position_m", converged_position_m, {.unit = "m", .min = 0.001, .max = 10, .doc = "AMCL: converged once the position error drops below this (amcl_converged_s)"});
    v.num("loop_true_distance_m", loop_true_distance_m, {.unit = "m", .min = 0.0, .max = 100, .doc = "a loop closure is true when its two true poses are this close (loop_closure_precision)"});
    v.text("map_file", map_file, "AMCL: the known map as a map_server YAML (e.g. DIR/map.yaml of `carbench slam`, or `carbench map export`), relative to the scenario file; empty: the world's ground-truth map");
    v.section("slam", slam);
    v.section("amcl", amcl);
  }
};

LocalizationSpec readLocalizationSpec(const core::Json* object, const std::string& source);

class LocalizationStage {
 public:
  // `known_map` is required for AMCL (ignored otherwise). `start` is the true start pose.
  LocalizationStage(const LocalizationSpec& spec, const core::OccupancyGrid* known_map, std::uint64_t seed,
                    const core::Pose2& start, const core::Pose2& laser_mount);
  ~LocalizationStage();

  // Every published estimator output (odom frame), in time order.
  void onOdometry(const core::Odometry& odom);
  void onScan(const core::LaserScan& scan);
  void finish();

  core::Pose2 mapToOdom() const { return map_to_odom_; }
  const LidarSlam* slam() const { return slam_.get(); }
  const Amcl* amcl() const { return amcl_.get(); }
  const LocalizationSpec& spec() const { return spec_; }

 private:
  bool odomAt(double t, core::Odometry* out) const;
  LocalizationSpec spec_;
  std::unique_ptr<LidarSlam> slam_;
  std::unique_ptr<Amcl> amcl_;
  std::deque<core::Odometry> history_;
  core::Pose2 map_to_odom_;
};

struct LocalizationSample {
  double t = 0.0;
  core::Pose2 truth;
  core::Pose2 estimate;  // map frame
};

// ate_rmse_m, rpe_trans_rmse_m, rpe_rot_rmse_rad, and for SLAM loop_closures,
// loop_closure_precision (1 when there is none), map_iou (when `truth_map`), for AMCL
// amcl_position_rms_m, amcl_yaw_rms_rad (after convergence) and amcl_converged_s (the run's
// duration + 1 when it never converged).
// The names localizationMetrics() can produce (scenario criteria may name them).
const std::vector<std::string>& localizationMetricNames();

std::map<std::string, double> localizationMetrics(const LocalizationStage& stage, const std::vector<LocalizationSample>& samples,
                                                  const core::OccupancyGrid* truth_map);

}  // namespace carbench::slam

// Odometry calibration: the left and right wheel radius and the track width that make the
// encoders reproduce a reference motion (ground truth in simulation; scan-matched or
// pose-graph motion on a real car), as a Ceres least-squares problem.
//
// The reference trajectory is cut into windows of `window_s`. In each window the wheel
// angles (interpolated linearly at the reference times) are integrated as exact arcs with the
// candidate (r_left, r_right, track) from the window's first reference pose, and the residual
// is the difference between that predicted relative motion and the reference's (x, y in the
// first pose's frame, each divided by sigma_xy_m; yaw divided by sigma_yaw_rad). Windows
// where the car barely moved are skipped. The covariance is Ceres' (J^T J)^-1 scaled by the
// reduced chi-square of the residuals, so it does not depend on the chosen sigmas' scale,
// only on their ratio.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/se2.h"

namespace carbench::estimation {

struct WheelAngleSample {
  double t = 0.0;      // s, measurement time
  double left = 0.0;   // rad, accumulated wheel angle
  double right = 0.0;  // rad
};

struct ReferencePose {
  double t = 0.0;  // s
  core::Pose2 pose;
};

struct CalibrationOptions {
  double window_s = 1.0;
  double sigma_xy_m = 0.002;
  double sigma_yaw_rad = 0.002;
  double min_travel_m = 0.02;  // windows with less wheel travel (and turn) are skipped
  int max_iterations = 100;
};

struct CalibrationResult {
  double left_radius_m = 0.0;
  double right_radius_m = 0.0;
  double track_m = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (left radius, right radius, track), m^2
  int windows = 0;                                        // windows used
  double rms_xy_m = 0.0;                                  // residual RMS after the fit
  double rms_yaw_rad = 0.0;
  bool converged = false;
  std::string report;  // Ceres' brief report

  double stddev(int i) const;
};

// Fits from the nominal values. Throws std::invalid_argument when there is too little data
// (fewer than three usable windows) or the problem is degenerate (straight driving only:
// the track is then unobservable).
CalibrationResult calibrateOdometry(const std::vector<WheelAngleSample>& wheels,
                                    const std::vector<ReferencePose>& reference, double nominal_radius_m,
                                    double nominal_track_m, const CalibrationOptions& options = {});

}  // namespace carbench::estimation

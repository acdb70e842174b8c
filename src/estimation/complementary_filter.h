// IMU attitude by a complementary filter, with gyro-bias estimation from stationary windows.
// Roll and pitch follow the gyro at short time scales and the accelerometer's gravity
// direction at long ones; yaw is the integrated (bias-corrected) gyro. The gyro bias is the
// mean gyro reading over stationary windows: `stationary_window_s` of uninterrupted samples
// with |a| within `accel_tolerance` of g and |omega| below `gyro_threshold_rps` (and, when the
// caller knows better, a still hint from the wheel encoders). Every completed window is
// added to the running mean, so each stop improves the estimate.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "core/messages.h"
#include "core/params.h"

namespace carbench::estimation {

struct ComplementaryFilterParams {
  double gravity_mps2 = 9.80665;
  double time_constant_s = 1.0;
  double stationary_window_s = 0.5;
  double accel_tolerance = 0.05;
  double gyro_threshold_rps = 0.1;

  template <class V>
  void visit(V& v) {
    v.num("gravity_mps2", gravity_mps2, {.unit = "m/s^2", .min = 9.0, .max = 10.5, .doc = "local gravity (the stationary test and the attitude use it)"});
    v.num("time_constant_s", time_constant_s, {.unit = "s", .min = 0.01, .max = 100.0, .doc = "roll/pitch follow the accelerometer with this time constant, the gyro below it"});
    v.num("stationary_window_s", stationary_window_s, {.unit = "s", .min = 0.05, .max = 10.0, .doc = "a gyro-bias window needs this long of uninterrupted stationary samples"});
    v.num("accel_tolerance", accel_tolerance, {.unit = "", .min = 0.001, .max = 0.5, .doc = "stationary when | |a| - g | < this fraction of g"});
    v.num("gyro_threshold_rps", gyro_threshold_rps, {.unit = "rad/s", .min = 0.001, .max = 1.0, .doc = "stationary when |omega| (raw gyro norm) is below this"});
  }
};

class ComplementaryFilter {
 public:
  explicit ComplementaryFilter(const ComplementaryFilterParams& params = {});

  // Forgets attitude and bias; yaw starts at `yaw` (rad).
  void reset(double yaw = 0.0);
  // One IMU sample (angular velocity in rad/s, specific force in m/s^2, sensor frame assumed
  // aligned with base_link). `still_hint` false means another sensor knows the car moves:
  // the sample then cannot count towards a bias window (the window restarts).
  void update(const core::Imu& imu, bool still_hint = true);

  double roll() const { return roll_; }    // rad
  double pitch() const { return pitch_; }  // rad
  double yaw() const { return yaw_; }      // rad, wrapped, from the bias-corrected gyro
  // Gyro bias estimate, rad/s per axis (zero until the first window completes).
  const Eigen::Vector3d& gyroBias() const { return bias_; }
  bool hasBias() const { return bias_samples_ > 0; }
  // Number of samples and completed windows behind gyroBias().
  std::int64_t biasSamples() const { return bias_samples_; }
  int biasWindows() const { return bias_windows_; }
  // True when the last sample met the stationary test.
  bool stationary() const { return stationary_; }
  // The stationary test on one sample (pure).
  bool isStationarySample(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const;

 private:
  ComplementaryFilterParams params_;
  bool initialised_ = false;
  double last_stamp_ = 0.0;
  double roll_ = 0.0, pitch_ = 0.0, yaw_ = 0.0;
  bool stationary_ = false;
  // The running window.
  Eigen::Vector3d window_sum_ = Eigen::Vector3d::Zero();
  std::int64_t window_count_ = 0;
  double window_start_ = 0.0;
  // Completed windows.
  Eigen::Vector3d bias_sum_ = Eigen::Vector3d::Zero();
  std::int64_t bias_samples_ = 0;
  int bias_windows_ = 0;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
};

}  // namespace carbench::estimation

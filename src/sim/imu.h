// 6-axis MEMS IMU (MPU6050 class): gyro and accelerometer with white noise, bias that starts
// at a random value and walks, scale-factor error and a mounting misalignment.
#pragma once

#include <Eigen/Core>

#include "core/messages.h"
#include "core/random.h"
#include "sim/car_params.h"
#include "sim/sensor_timing.h"

namespace carbench::sim {

struct ImuParams {
  SensorTiming timing{true, 200.0, 0.0, 0.002};
  MountParams mount = SensorMounts{}.imu;
  double gyro_noise_std = 0.0009;
  double gyro_bias_std = 3.4e-5;
  double gyro_bias_walk = 5.0e-7;
  double gyro_scale_error = 0.0;
  double accel_noise_std = 0.04;
  double accel_bias_std = 0.05;
  double accel_bias_walk = 1.0e-4;
  double accel_scale_error = 0.0;
  double misalign_roll_rad = 0.0;
  double misalign_pitch_rad = 0.0;
  double misalign_yaw_rad = 0.0;

  template <class V>
  void visit(V& v) {
    timing.visit(v);
    v.section("mount", mount);
    v.num("gyro_noise_std", gyro_noise_std, {.unit = "rad/s", .min = 0, .max = 1, .doc = "white noise per sample (MPU6050: 0.005 deg/s/sqrt(Hz) at 200 Hz ~ 0.0009)"});
    v.num("gyro_bias_std", gyro_bias_std, {.unit = "rad/s", .min = 0, .max = 1, .doc = "std of the bias at power-up after calibration (3.4e-5 rad/s = 7 deg/h, the bias instability)"});
    v.num("gyro_bias_walk", gyro_bias_walk, {.unit = "rad/s/sqrt(s)", .min = 0, .max = 0.1, .doc = "bias random walk"});
    v.num("gyro_scale_error", gyro_scale_error, {.unit = "", .min = -0.2, .max = 0.2, .doc = "fractional scale-factor error (0.01 = reads 1% high)"});
    v.num("accel_noise_std", accel_noise_std, {.unit = "m/s^2", .min = 0, .max = 10, .doc = "white noise per sample"});
    v.num("accel_bias_std", accel_bias_std, {.unit = "m/s^2", .min = 0, .max = 10, .doc = "std of the power-up bias"});
    v.num("accel_bias_walk", accel_bias_walk, {.unit = "m/s^2/sqrt(s)", .min = 0, .max = 1, .doc = "bias random walk"});
    v.num("accel_scale_error", accel_scale_error, {.unit = "", .min = -0.2, .max = 0.2, .doc = "fractional scale-factor error"});
    v.num("misalign_roll_rad", misalign_roll_rad, {.unit = "rad", .min = -0.5, .max = 0.5, .doc = "unknown mounting error about x, beyond the nominal mount"});
    v.num("misalign_pitch_rad", misalign_pitch_rad, {.unit = "rad", .min = -0.5, .max = 0.5, .doc = "unknown mounting error about y"});
    v.num("misalign_yaw_rad", misalign_yaw_rad, {.unit = "rad", .min = -0.5, .max = 0.5, .doc = "unknown mounting error about z"});
  }
};

class ImuModel {
 public:
  ImuModel(const ImuParams& params, std::uint64_t seed);
  // True angular velocity and specific force in the nominal sensor frame.
  core::Imu sample(double stamp, const Eigen::Vector3d& true_rate, const Eigen::Vector3d& true_specific_force);
  const Eigen::Vector3d& gyroBias() const { return gyro_bias_; }
  const Eigen::Vector3d& accelBias() const { return accel_bias_; }

 private:
  ImuParams params_;
  core::RandomStream rng_;
  Eigen::Matrix3d misalign_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  double sqrt_period_;
};

}  // namespace carbench::sim

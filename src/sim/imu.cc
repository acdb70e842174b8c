#include "sim/imu.h"

#include <cmath>

#include <Eigen/Geometry>

namespace carbench::sim {

ImuModel::ImuModel(const ImuParams& params, std::uint64_t seed)
    : params_(params), rng_(seed, "imu"), sqrt_period_(std::sqrt(1.0 / params.timing.rate_hz)) {
  misalign_ = (Eigen::AngleAxisd(params.misalign_yaw_rad, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(params.misalign_pitch_rad, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(params.misalign_roll_rad, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix()
                  .transpose();
  for (int i = 0; i < 3; ++i) gyro_bias_[i] = rng_.normal(0.0, params.gyro_bias_std);
  for (int i = 0; i < 3; ++i) accel_bias_[i] = rng_.normal(0.0, params.accel_bias_std);
}

core::Imu ImuModel::sample(double stamp, const Eigen::Vector3d& true_rate, const Eigen::Vector3d& true_specific_force) {
  core::Imu msg;
  msg.stamp = stamp;
  const Eigen::Vector3d w = misalign_ * true_rate;
  const Eigen::Vector3d f = misalign_ * true_specific_force;
  for (int i = 0; i < 3; ++i) {
    gyro_bias_[i] += params_.gyro_bias_walk * sqrt_period_ * rng_.normal();
    accel_bias_[i] += params_.accel_bias_walk * sqrt_period_ * rng_.normal();
    msg.angular_velocity[i] = (1.0 + params_.gyro_scale_error) * w[i] + gyro_bias_[i] + params_.gyro_noise_std * rng_.normal();
    msg.linear_acceleration[i] =
        (1.0 + params_.accel_scale_error) * f[i] + accel_bias_[i] + params_.accel_noise_std * rng_.normal();
  }
  msg.angular_velocity_variance = params_.gyro_noise_std * params_.gyro_noise_std;
  msg.linear_acceleration_variance = params_.accel_noise_std * params_.accel_noise_std;
  return msg;
}

}  // namespace carbench::sim

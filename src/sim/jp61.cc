#include "sim/jp61.h"

#include <cmath>

#include "core/angles.h"

namespace carbench::sim {

Jp61Model::Jp61Model(const Jp61Params& params, std::uint64_t seed) : params_(params), rng_(seed, "jp61") {
  offset_ = rng_.uniform(-params.zero_offset_max_rad, params.zero_offset_max_rad);
  bias_ = rng_.uniform(-params.bias_max, params.bias_max);
}

void Jp61Model::integrate(double true_rate_z, const Eigen::Vector3d& specific_force, double dt) {
  const double a_rate = 1.0 - std::exp(-2.0 * core::kPi * params_.bandwidth_hz * dt);
  rate_lp_ += a_rate * (true_rate_z - rate_lp_);
  if (!accel_init_) {
    accel_lp_ = specific_force;
    accel_init_ = true;
  }
  const double a_hp = 1.0 - std::exp(-2.0 * core::kPi * params_.vibration_highpass_hz * dt);
  accel_lp_ += a_hp * (specific_force - accel_lp_);
  const double vibration_power = (specific_force - accel_lp_).squaredNorm();
  vibration_sum_ += vibration_power;
  ++steps_;
  if (params_.bias_walk > 0.0) bias_ += params_.bias_walk * std::sqrt(dt) * rng_.normal();
  const double error_rate = params_.scale_error * rate_lp_ + bias_ + params_.vibration_drift * vibration_power;
  drift_ += error_rate * dt;
  angle_ += (rate_lp_ + error_rate) * dt;
}

std::optional<core::YawAngle> Jp61Model::read(double stamp) {
  // Draw the noise before the failure test so a failed read does not shift later noise.
  const double noise = params_.noise_std * rng_.normal();
  if (rng_.bernoulli(params_.read_failure_prob)) return std::nullopt;
  // The part sends degrees as a 32-bit float: that rounding is part of the output.
  const auto degrees = static_cast<float>(core::radToDeg(angle_ + offset_ + noise));
  core::YawAngle msg;
  msg.stamp = stamp;
  msg.yaw = core::degToRad(static_cast<double>(degrees));
  msg.yaw_variance = params_.noise_std * params_.noise_std;
  return msg;
}

}  // namespace carbench::sim

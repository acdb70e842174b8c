#include "estimation/complementary_filter.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::estimation {

ComplementaryFilter::ComplementaryFilter(const ComplementaryFilterParams& params) : params_(params) {}

void ComplementaryFilter::reset(double yaw) {
  const ComplementaryFilterParams p = params_;
  *this = ComplementaryFilter(p);
  yaw_ = core::wrapAngle(yaw);
}

bool ComplementaryFilter::isStationarySample(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
  const double g = params_.gravity_mps2;
  return std::abs(accel.norm() - g) < params_.accel_tolerance * g && gyro.norm() < params_.gyro_threshold_rps;
}

void ComplementaryFilter::update(const core::Imu& imu, bool still_hint) {
  const Eigen::Vector3d& w_raw = imu.angular_velocity;
  const Eigen::Vector3d& a = imu.linear_acceleration;
  if (!w_raw.allFinite() || !a.allFinite()) return;

  const double g = params_.gravity_mps2;
  const bool accel_is_gravity = std::abs(a.norm() - g) < params_.accel_tolerance * g;
  const double roll_acc = std::atan2(a.y(), a.z());
  const double pitch_acc = std::atan2(-a.x(), std::hypot(a.y(), a.z()));

  if (!initialised_) {
    initialised_ = true;
    last_stamp_ = imu.stamp;
    if (accel_is_gravity) {
      roll_ = roll_acc;
      pitch_ = pitch_acc;
    }
  } else {
    const double dt = imu.stamp - last_stamp_;
    if (dt > 0.0) {
      last_stamp_ = imu.stamp;
      const Eigen::Vector3d w = w_raw - bias_;
      // ZYX Euler-angle rates from body rates.
      const double sr = std::sin(roll_), cr = std::cos(roll_);
      const double cp = std::max(std::cos(pitch_), 1e-6), tp = std::sin(pitch_) / cp;
      roll_ += dt * (w.x() + sr * tp * w.y() + cr * tp * w.z());
      pitch_ += dt * (cr * w.y() - sr * w.z());
      yaw_ = core::wrapAngle(yaw_ + dt * (sr * w.y() + cr * w.z()) / cp);
      // Only a specific force that looks like gravity says where down is.
      if (accel_is_gravity) {
        const double k = dt / (params_.time_constant_s + dt);
        roll_ += k * core::angleDiff(roll_acc, roll_);
        pitch_ += k * (pitch_acc - pitch_);
      }
      roll_ = core::wrapAngle(roll_);
    }
  }

  stationary_ = still_hint && isStationarySample(w_raw, a);
  if (!stationary_) {
    window_sum_.setZero();
    window_count_ = 0;
    return;
  }
  if (window_count_ == 0) window_start_ = imu.stamp;
  window_sum_ += w_raw;
  ++window_count_;
  if (imu.stamp - window_start_ >= params_.stationary_window_s) {
    bias_sum_ += window_sum_;
    bias_samples_ += window_count_;
    ++bias_windows_;
    bias_ = bias_sum_ / static_cast<double>(bias_samples_);
    window_sum_.setZero();
    window_count_ = 0;
  }
}

}  // namespace carbench::estimation

#include "estimation/wheel_odometry.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::estimation {

WheelOdometry::WheelOdometry(const CarNominal& car, double wheel_variance_per_m)
    : car_(car), wheel_variance_per_m_(wheel_variance_per_m) {}

void WheelOdometry::reset(const core::Pose2& pose, double stamp) {
  pose_ = {pose.x, pose.y, core::wrapAngle(pose.yaw)};
  stamp_ = stamp;
  twist_ = {};
  distance_ = 0.0;
  pose_cov_.setZero();
  twist_cov_.setZero();
  has_baseline_ = false;
  last_ticks_ = {};
  last_sample_stamp_ = -std::numeric_limits<double>::infinity();
}

Eigen::Matrix3d WheelOdometry::propagateCovariance(const Eigen::Matrix3d& cov, double yaw, double left_m,
                                                   double right_m, double track_m, double wheel_variance_per_m) {
  const BodyIncrement inc = bodyIncrement(left_m, right_m, track_m);
  const double heading = yaw + 0.5 * inc.yaw_rad;
  const double c = std::cos(heading), s = std::sin(heading);
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  f(0, 2) = -inc.distance_m * s;
  f(1, 2) = inc.distance_m * c;
  // d(x, y, yaw) / d(distance, dyaw), to first order in dyaw.
  Eigen::Matrix<double, 3, 2> g_body;
  g_body << c, -0.5 * inc.distance_m * s, s, 0.5 * inc.distance_m * c, 0.0, 1.0;
  Eigen::Matrix2d body_from_wheels;
  body_from_wheels << 0.5, 0.5, -1.0 / track_m, 1.0 / track_m;
  const Eigen::Matrix<double, 3, 2> g = g_body * body_from_wheels;
  const Eigen::Vector2d wheel_var(wheel_variance_per_m * std::abs(left_m), wheel_variance_per_m * std::abs(right_m));
  return f * cov * f.transpose() + g * wheel_var.asDiagonal() * g.transpose();
}

std::optional<OdometryStep> WheelOdometry::update(const core::WheelEncoders& msg) {
  CarNominal car = car_;
  if (car.ticks_per_rev <= 0) car.ticks_per_rev = msg.ticks_per_rev;
  if (car.ticks_per_rev <= 0) return std::nullopt;
  if (!has_baseline_) {
    has_baseline_ = true;
    last_ticks_ = msg.ticks;
    last_sample_stamp_ = msg.stamp;
    return std::nullopt;
  }
  // One encoder stream arrives in order; an old or repeated sample cannot be differenced.
  if (!(msg.stamp > last_sample_stamp_)) return std::nullopt;
  const double dt = msg.stamp - last_sample_stamp_;
  const std::int64_t d_left = msg.ticks[0] - last_ticks_[0];
  const std::int64_t d_right = msg.ticks[1] - last_ticks_[1];
  const double left_m = ticksToDistance(d_left, car.wheel_radius_m, car.ticks_per_rev);
  const double right_m = ticksToDistance(d_right, car.wheel_radius_m, car.ticks_per_rev);

  OdometryStep step;
  step.stamp = msg.stamp;
  step.dt = dt;
  step.increment = bodyIncrement(left_m, right_m, car.track_m);
  step.twist = {step.increment.distance_m / dt, step.increment.yaw_rad / dt};
  step.moved = d_left != 0 || d_right != 0;

  pose_cov_ = propagateCovariance(pose_cov_, pose_.yaw, left_m, right_m, car.track_m, wheel_variance_per_m_);
  pose_ = integrateArc(pose_, step.increment.distance_m, step.increment.yaw_rad);
  twist_ = step.twist;
  distance_ += std::abs(step.increment.distance_m);
  stamp_ = msg.stamp;

  // Quantisation: each wheel's tick difference has variance 1/6 tick^2.
  const double quantum = ticksToDistance(1, car.wheel_radius_m, car.ticks_per_rev) / dt;
  const double wheel_var = quantum * quantum / 6.0;
  twist_cov_.setZero();
  twist_cov_(0, 0) = 0.5 * wheel_var;                         // (l + r) / 2
  twist_cov_(1, 1) = kLateralVelocityVariance;
  twist_cov_(2, 2) = 2.0 * wheel_var / (car.track_m * car.track_m);  // (r - l) / track

  last_ticks_ = msg.ticks;
  last_sample_stamp_ = msg.stamp;
  return step;
}

core::Odometry WheelOdometry::predict(double now, double max_prediction_s) const {
  core::Odometry out;
  out.stamp = now;
  out.frame = core::Frame::kOdom;
  out.child_frame = core::Frame::kBaseLink;
  out.pose = pose_;
  out.pose_covariance = pose_cov_;
  out.linear_x = twist_.v;
  out.angular_z = twist_.omega;
  out.twist_covariance = twist_cov_;
  const double dt = std::clamp(now - stamp_, 0.0, max_prediction_s);
  if (dt > 0.0) {
    out.pose = integrateArc(pose_, twist_.v * dt, twist_.omega * dt);
    const WheelSpeeds w = wheelSpeedsFromTwist(twist_.v, twist_.omega, car_.track_m);
    out.pose_covariance =
        propagateCovariance(pose_cov_, pose_.yaw, w.left_mps * dt, w.right_mps * dt, car_.track_m, wheel_variance_per_m_);
  }
  return out;
}

WheelOdometryEstimator::WheelOdometryEstimator(const CarNominal& car, const WheelOdometryParams& params)
    : params_(params), odometry_(car, params.wheel_variance_per_m) {}

void WheelOdometryEstimator::reset(const core::Pose2& initial_pose, double stamp) { odometry_.reset(initial_pose, stamp); }

void WheelOdometryEstimator::onEncoders(const core::WheelEncoders& msg) { odometry_.update(msg); }

core::Odometry WheelOdometryEstimator::estimate(double now) const {
  return odometry_.predict(now, params_.max_prediction_s);
}

}  // namespace carbench::estimation

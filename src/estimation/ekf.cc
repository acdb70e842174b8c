#include "estimation/ekf.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::estimation {
namespace {

// More held measurements than this (a sensor stamping far in the future would hold all the
// others) are released oldest first.
constexpr std::size_t kMaxHeld = 4096;
// Initial variance of v and omega: the car is at rest at reset.
constexpr double kInitialTwistVariance = 1e-4;
// Initial variance of the pose: reset's pose is known.
constexpr double kInitialPoseVariance = 1e-9;
// Gyro z variance when both the parameter and the message say 0.
constexpr double kFallbackGyroVariance = 4e-4;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

template <class P>
P readEkfParams(const core::Json* object, const std::string& source, const std::string& prefix) {
  P p = core::readComponentParams<P>(object, source, prefix);
  if (auto c = readSensorConfig(object, source, prefix, "odom0_config")) p.odom0_config = *c;
  if (auto c = readSensorConfig(object, source, prefix, "imu0_config")) p.imu0_config = *c;
  checkSensorConfig(p.odom0_config, {RlField::kX, RlField::kY, RlField::kYaw, RlField::kVx, RlField::kVy, RlField::kVyaw},
                    source, prefix + "odom0_config",
                    "wheel odometry gives x, y, yaw, vx, vy, vyaw; the state has no acceleration");
  checkSensorConfig(p.imu0_config, {RlField::kVyaw}, source, prefix + "imu0_config",
                    "the Imu message has no orientation and the state no acceleration; only vyaw (gyro z) is fused");
  return p;
}

template EkfParams readEkfParams<EkfParams>(const core::Json*, const std::string&, const std::string&);
template EkfJp61Params readEkfParams<EkfJp61Params>(const core::Json*, const std::string&, const std::string&);

double measurementStamp(const EkfMeasurement& m) {
  return std::visit([](const auto& x) { return x.stamp; }, m);
}

// ---------------------------------------------------------------------------------------------
// EkfCore

EkfCore::EkfCore(const EkfParams& params)
    : params_(params), cf_(params.complementary), history_(params.yaw_history_s) {
  bias_state_ = params.gyro_bias == "state";
  bias_stationary_ = params.gyro_bias == "stationary";
  jp61_mode_ = params.jp61_fusion == "adaptive" ? 1 : params.jp61_fusion == "ekf_measurement" ? 2 : 0;
  weights_ = {params.jp61_alpha_static, params.jp61_alpha_turning, params.jp61_alpha_default,
              params.jp61_turn_rate_rps, params.jp61_static_speed_mps, params.jp61_static_rate_rps};
  q_ << params.process_noise_xy, params.process_noise_xy, params.process_noise_yaw, params.process_noise_v,
      params.process_noise_omega, bias_state_ ? params.process_noise_gyro_bias : 0.0;
}

void EkfCore::reset(const core::Pose2& pose, double stamp) {
  PlanarEkf::Matrix p0 = PlanarEkf::Matrix::Zero();
  p0(PlanarEkf::kX, PlanarEkf::kX) = kInitialPoseVariance;
  p0(PlanarEkf::kY, PlanarEkf::kY) = kInitialPoseVariance;
  p0(PlanarEkf::kYaw, PlanarEkf::kYaw) = kInitialPoseVariance;
  p0(PlanarEkf::kV, PlanarEkf::kV) = kInitialTwistVariance;
  p0(PlanarEkf::kOmega, PlanarEkf::kOmega) = kInitialTwistVariance;
  if (bias_state_) p0(PlanarEkf::kBias, PlanarEkf::kBias) = params_.initial_gyro_bias_std * params_.initial_gyro_bias_std;
  ekf_.reset(pose, stamp, p0);
  cf_.reset(pose.yaw);
  history_.clear();
  // The car stood at its initial pose before reset: a JP61 reading stamped a little before
  // reset (its group delay) still finds a reference.
  history_.push(stamp - params_.yaw_history_s, ekf_.x()(PlanarEkf::kYaw), 0.0);
  history_.push(stamp, ekf_.x()(PlanarEkf::kYaw), 0.0);
  zero_.reset();
  still_ = true;
  late_ = 0;
  dropped_yaw_ = 0;
}

void EkfCore::advance(double stamp) {
  if (stamp > ekf_.time()) ekf_.predict(stamp - ekf_.time(), q_);
  else if (stamp < ekf_.time()) ++late_;
}

void EkfCore::record() { history_.push(ekf_.time(), ekf_.x()(PlanarEkf::kYaw), ekf_.x()(PlanarEkf::kOmega)); }

void EkfCore::process(const EkfMeasurement& m) {
  std::visit(Overloaded{[this](const TwistMeasurement& x) { onTwist(x); }, [this](const PoseMeasurement& x) { onPose(x); },
                        [this](const core::Imu& x) { onImu(x); }, [this](const core::YawAngle& x) { onYaw(x); }},
             m);
}

void EkfCore::onTwist(const TwistMeasurement& m) {
  if (!std::isfinite(m.v) || !std::isfinite(m.omega)) return;
  advance(m.stamp);
  still_ = m.still;
  const auto h_v = PlanarEkf::unitRow(PlanarEkf::kV);
  const auto h_w = PlanarEkf::unitRow(PlanarEkf::kOmega);
  if (params_.zero_velocity_update && m.still) {
    ekf_.update(h_v, -ekf_.x()(PlanarEkf::kV), params_.zero_velocity_variance);
    ekf_.update(h_w, -ekf_.x()(PlanarEkf::kOmega), params_.zero_velocity_variance);
  } else {
    // vy is not a state: the model's lateral velocity is zero, so fusing vy = 0 changes nothing.
    if (params_.odom0_config[RlField::kVx]) ekf_.update(h_v, m.v - ekf_.x()(PlanarEkf::kV), params_.odom0_linear_variance);
    if (params_.odom0_config[RlField::kVyaw]) {
      ekf_.update(h_w, m.omega - ekf_.x()(PlanarEkf::kOmega), params_.odom0_angular_variance);
    }
  }
  record();
}

void EkfCore::onPose(const PoseMeasurement& m) {
  advance(m.stamp);
  const auto& x = ekf_.x();
  if (params_.odom0_config[RlField::kX]) {
    ekf_.update(PlanarEkf::unitRow(PlanarEkf::kX), m.pose.x - x(PlanarEkf::kX), params_.odom0_pose_variance_xy);
  }
  if (params_.odom0_config[RlField::kY]) {
    ekf_.update(PlanarEkf::unitRow(PlanarEkf::kY), m.pose.y - ekf_.x()(PlanarEkf::kY), params_.odom0_pose_variance_xy);
  }
  if (params_.odom0_config[RlField::kYaw]) {
    ekf_.update(PlanarEkf::unitRow(PlanarEkf::kYaw), core::angleDiff(m.pose.yaw, ekf_.x()(PlanarEkf::kYaw)),
                params_.odom0_pose_variance_yaw);
  }
  record();
}

void EkfCore::onImu(const core::Imu& m) {
  if (!m.angular_velocity.allFinite()) return;
  advance(m.stamp);
  cf_.update(m, still_);
  if (params_.imu0_config[RlField::kVyaw]) {
    double gz = m.angular_velocity.z();
    if (bias_stationary_) gz -= cf_.gyroBias().z();
    auto h = PlanarEkf::unitRow(PlanarEkf::kOmega);
    if (bias_state_) h(PlanarEkf::kBias) = 1.0;
    double r = params_.imu0_angular_velocity_variance;
    if (r <= 0.0) r = m.angular_velocity_variance > 0.0 ? m.angular_velocity_variance : kFallbackGyroVariance;
    ekf_.update(h, gz - (h * ekf_.x())(0, 0), r);
  }
  record();
}

void EkfCore::onYaw(const core::YawAngle& m) {
  if (jp61_mode_ == 0) return;
  if (!std::isfinite(m.yaw) || !std::isfinite(m.stamp)) {
    ++dropped_yaw_;
    return;
  }
  advance(m.stamp);
  const double t_ref = m.stamp - (params_.jp61_latency_compensation ? params_.jp61_group_delay_s : 0.0);
  const std::optional<double> ref = history_.at(t_ref);
  if (!ref) {
    ++dropped_yaw_;
    return;
  }
  if (!zero_.calibrated()) {
    if (still_) {
      zero_.addStill(m.stamp, m.yaw, *ref);
      if (zero_.span() >= params_.jp61_calibration_s) zero_.finish();
    } else if (zero_.samples() > 0) {
      zero_.finish();  // the car moved before the calibration time was up: use what we have
    } else {
      zero_.calibrateFrom(m.yaw, *ref);  // never still: align the JP61 with the estimate once
    }
    if (!zero_.calibrated()) return;
  }
  const double innovation = core::angleDiff(zero_.worldYaw(m.yaw), *ref);
  const auto h = PlanarEkf::unitRow(PlanarEkf::kYaw);
  double dyaw = 0.0;
  if (jp61_mode_ == 1) {
    // yaw_fused = yaw_jp61 + alpha * angleDiff(yaw_odom, yaw_jp61), evaluated at the reading's
    // stamp; the same correction is applied to the current yaw.
    const double alpha = adaptiveOdomWeight(ekf_.x()(PlanarEkf::kV), ekf_.x()(PlanarEkf::kOmega), weights_);
    PlanarEkf::Vector k = PlanarEkf::Vector::Zero();
    k(PlanarEkf::kYaw) = 1.0 - alpha;
    ekf_.applyGain(k, h, innovation, params_.jp61_yaw_variance);
    dyaw = (1.0 - alpha) * innovation;
  } else {
    dyaw = ekf_.update(h, innovation, params_.jp61_yaw_variance)(PlanarEkf::kYaw);
  }
  history_.shift(t_ref, dyaw);
  record();
}

core::Odometry EkfCore::output(double now) const {
  PlanarEkf f = ekf_;
  const double dt = std::min(now - f.time(), params_.max_prediction_s);
  if (dt > 0.0) f.predict(dt, q_);
  const auto& x = f.x();
  const auto& p = f.P();
  core::Odometry out;
  out.stamp = now;
  out.frame = core::Frame::kOdom;
  out.child_frame = core::Frame::kBaseLink;
  out.pose = f.pose();
  out.linear_x = x(PlanarEkf::kV);
  out.linear_y = 0.0;
  out.angular_z = x(PlanarEkf::kOmega);
  out.pose_covariance = p.topLeftCorner<3, 3>();
  out.twist_covariance.setZero();
  out.twist_covariance(0, 0) = p(PlanarEkf::kV, PlanarEkf::kV);
  out.twist_covariance(0, 2) = p(PlanarEkf::kV, PlanarEkf::kOmega);
  out.twist_covariance(2, 0) = p(PlanarEkf::kOmega, PlanarEkf::kV);
  out.twist_covariance(2, 2) = p(PlanarEkf::kOmega, PlanarEkf::kOmega);
  out.twist_covariance(1, 1) = kLateralVelocityVariance;
  return out;
}

// ---------------------------------------------------------------------------------------------
// EkfEstimator

EkfEstimator::EkfEstimator(const CarNominal& car, const EkfParams& params)
    : params_(params), odometry_(car, params.wheel_variance_per_m), core_(params), ahead_(params) {
  fuse_pose_ = params.odom0_config[RlField::kX] || params.odom0_config[RlField::kY] || params.odom0_config[RlField::kYaw];
  fuse_jp61_ = params.jp61_fusion != "none";
  reset({}, 0.0);
}

void EkfEstimator::reset(const core::Pose2& initial_pose, double stamp) {
  odometry_.reset(initial_pose, stamp);
  core_.reset(initial_pose, stamp);
  pending_.clear();
  ahead_valid_ = false;
  newest_stamp_ = stamp;
  last_motion_stamp_ = -std::numeric_limits<double>::infinity();
}

void EkfEstimator::onEncoders(const core::WheelEncoders& msg) {
  const std::optional<OdometryStep> step = odometry_.update(msg);
  if (!step) return;
  if (step->moved) last_motion_stamp_ = msg.stamp;
  TwistMeasurement t;
  t.stamp = msg.stamp - 0.5 * step->dt;
  t.v = step->twist.v;
  t.omega = step->twist.omega;
  t.still = msg.stamp - last_motion_stamp_ >= params_.still_time_s;
  push(t);
  if (fuse_pose_) push(PoseMeasurement{msg.stamp, odometry_.pose()});
}

void EkfEstimator::onImu(const core::Imu& msg) {
  // A mask that fuses nothing ignores the IMU entirely (its bias estimate serves only the fusion).
  if (params_.imu0_config[RlField::kVyaw]) push(msg);
}

void EkfEstimator::onYaw(const core::YawAngle& msg) {
  if (!fuse_jp61_) return;
  core::YawAngle m = msg;
  // Without compensation the reading counts as taken when it arrives: the newest stamp seen.
  if (!params_.jp61_latency_compensation) m.stamp = std::max(newest_stamp_, msg.stamp);
  push(m);
}

void EkfEstimator::push(EkfMeasurement m) {
  const double stamp = measurementStamp(m);
  if (!std::isfinite(stamp)) return;
  newest_stamp_ = std::max(newest_stamp_, stamp);
  // Stable: equal stamps keep their arrival order.
  const auto it = std::upper_bound(pending_.begin(), pending_.end(), stamp,
                                   [](double s, const EkfMeasurement& e) { return s < measurementStamp(e); });
  if (static_cast<std::size_t>(it - pending_.begin()) < ahead_count_) ahead_valid_ = false;
  pending_.insert(it, std::move(m));
  release();
}

void EkfEstimator::release() {
  while (!pending_.empty() &&
         (measurementStamp(pending_.front()) <= newest_stamp_ - params_.reorder_window_s || pending_.size() > kMaxHeld)) {
    core_.process(pending_.front());
    pending_.pop_front();
    // ahead_ already holds the released measurement; one that holds nothing is now behind core_.
    if (ahead_count_ > 0) --ahead_count_;
    else ahead_valid_ = false;
  }
}

const EkfCore& EkfEstimator::withPending() const {
  if (pending_.empty()) return core_;
  if (!ahead_valid_) {
    ahead_ = core_;
    ahead_count_ = 0;
    ahead_valid_ = true;
  }
  for (; ahead_count_ < pending_.size(); ++ahead_count_) ahead_.process(pending_[ahead_count_]);
  return ahead_;
}

core::Odometry EkfEstimator::estimate(double now) const {
  return withPending().output(now);
}

double EkfEstimator::gyroBias() const {
  const EkfCore& c = withPending();
  if (params_.gyro_bias == "state") return c.filter().x()(PlanarEkf::kBias);
  if (params_.gyro_bias == "stationary") return c.complementary().gyroBias().z();
  return 0.0;
}

}  // namespace carbench::estimation

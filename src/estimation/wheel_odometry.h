// Wheel odometry: dead reckoning from encoder ticks through the nominal (possibly wrong) car
// geometry. Every encoder sample is integrated as an exact circular arc; the velocities are
// the tick differences over the sample interval.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Core>

#include "core/messages.h"
#include "core/params.h"
#include "core/se2.h"
#include "estimation/estimator.h"
#include "estimation/kinematics.h"

namespace carbench::estimation {

// Variance of the lateral velocity that every estimator here reports, (m/s)^2: the model is
// non-holonomic (vy = 0); 1 mm/s stands for tyre slip the model does not know.
inline constexpr double kLateralVelocityVariance = 1e-6;

// What one encoder sample contributed.
struct OdometryStep {
  double stamp = 0.0;   // s, stamp of the newer sample
  double dt = 0.0;      // s, since the previous sample
  BodyIncrement increment;
  BodyTwist twist;      // mean over the interval: increment / dt
  bool moved = false;   // some tick changed
};

// The tracker itself (used by the "wheel_odometry" estimator and by the EKF's preprocessing).
// Pose covariance grows with distance: each wheel's travel d gets the variance
// `wheel_variance_per_m * |d|` (independent between samples and wheels, the usual
// proportional odometry error model), propagated through the arc's Jacobians. The twist
// covariance is the tick quantisation: a tick difference has variance 1/6 tick^2.
// Ticks convert with the nominal ticks_per_rev (the message's only when the nominal one is
// not positive).
class WheelOdometry {
 public:
  WheelOdometry(const CarNominal& car, double wheel_variance_per_m);

  // Starts over at `pose`; the next encoder sample only sets the tick baseline.
  void reset(const core::Pose2& pose, double stamp);
  // Integrates one sample. Returns nothing for the first sample after reset (no difference
  // yet), for a sample not newer than the previous one, and when no ticks_per_rev is known.
  std::optional<OdometryStep> update(const core::WheelEncoders& msg);

  const core::Pose2& pose() const { return pose_; }
  // Stamp of the last integrated sample (the reset stamp before any), s.
  double stamp() const { return stamp_; }
  const BodyTwist& twist() const { return twist_; }
  // Distance rolled by the axle centre since reset (absolute values summed), m.
  double distance() const { return distance_; }
  // x, y, yaw covariance of the pose, m^2 and rad^2.
  const Eigen::Matrix3d& poseCovariance() const { return pose_cov_; }
  // vx, vy, wz covariance of the last twist, (m/s)^2 and (rad/s)^2.
  const Eigen::Matrix3d& twistCovariance() const { return twist_cov_; }
  bool hasBaseline() const { return has_baseline_; }

  // Odometry at `now`: the pose predicted forward along the current arc for at most
  // `max_prediction_s` past the last sample (never backwards), its covariance grown likewise.
  core::Odometry predict(double now, double max_prediction_s) const;

  // Propagates `cov` (x, y, yaw) through one arc of wheel travel (left_m, right_m) started
  // at heading `yaw`, adding the wheel noise. Pure; used by predict() and update().
  static Eigen::Matrix3d propagateCovariance(const Eigen::Matrix3d& cov, double yaw, double left_m, double right_m,
                                             double track_m, double wheel_variance_per_m);

 private:
  CarNominal car_;
  double wheel_variance_per_m_;
  core::Pose2 pose_;
  double stamp_ = 0.0;
  BodyTwist twist_;
  double distance_ = 0.0;
  Eigen::Matrix3d pose_cov_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d twist_cov_ = Eigen::Matrix3d::Zero();
  bool has_baseline_ = false;
  std::array<std::int64_t, 2> last_ticks_{};
  double last_sample_stamp_ = -std::numeric_limits<double>::infinity();
};

// Parameters of the "wheel_odometry" estimator.
struct WheelOdometryParams {
  double wheel_variance_per_m = 1e-4;
  double max_prediction_s = 0.2;

  template <class V>
  void visit(V& v) {
    v.num("wheel_variance_per_m", wheel_variance_per_m,
          {.unit = "m^2/m", .min = 0.0, .max = 1.0,
           .doc = "variance added to each wheel's travel per metre it rolls (1e-4: 1 cm std after 1 m); the pose covariance grows with distance"});
    v.num("max_prediction_s", max_prediction_s,
          {.unit = "s", .min = 0.0, .max = 5.0,
           .doc = "estimate(now) predicts the last pose forward with the last velocities for at most this long (then holds)"});
  }
};

// "wheel_odometry": odometry only; ignores IMU, JP61 and scans.
class WheelOdometryEstimator final : public Estimator {
 public:
  WheelOdometryEstimator(const CarNominal& car, const WheelOdometryParams& params);
  void reset(const core::Pose2& initial_pose, double stamp) override;
  void onEncoders(const core::WheelEncoders& msg) override;
  core::Odometry estimate(double now) const override;

  const WheelOdometry& odometry() const { return odometry_; }

 private:
  WheelOdometryParams params_;
  WheelOdometry odometry_;
};

}  // namespace carbench::estimation

// "ekf" and "ekf_jp61": an extended Kalman filter in the spirit of robot_localization's
// ekf_localization_node with two_d_mode, for a differential-drive car.
//
// State: x, y, yaw (world frame, starting at reset's pose), v, omega (base_link), and gyro z
// bias (estimated only with gyro_bias = "state"). Constant-velocity process model with
// process-noise densities. Sensors, each with a robot_localization-style 15-element mask:
//   odom0: the wheel odometry, computed from encoder ticks with the nominal geometry. Default
//          mask fuses vx and vyaw (its twist). Fusing its x, y, yaw as well (as the field
//          config did) counts the same ticks twice, once through the twist the state
//          integrates and once as a pose built from that twist: the pose update adds no
//          information, only confidence, so the covariance shrinks while the drift does not.
//          Supported, not default.
//   imu0:  the IMU gyro z. Default mask fuses vyaw only (the Imu message has no orientation,
//          and the state has no acceleration).
//   JP61:  jp61_fusion = "none" (ekf's default), "adaptive" (ekf_jp61's default: the field
//          practice's weighted blend) or "ekf_measurement" (an ordinary yaw measurement).
//
// Timing. Messages arrive in delivery order, each stamped with its measurement time; the
// sensors' latencies (encoders 2 ms, IMU 2 ms, JP61 12.3 ms) interleave the stamps. A
// reorder buffer holds every measurement until the newest stamp seen is `reorder_window_s`
// past it and processes them in stamp order, so the filter sees each sensor at its own
// time. estimate(now) works on a copy: it applies the held measurements too, then predicts
// to `now`, so holding costs no latency. The copy is kept between calls and is given only the
// held measurements it has not seen yet, so an estimate costs one update per new measurement
// and allocates nothing. A measurement older than the filter time (later than the window) is
// applied at the filter time; a JP61 reading then still compares with the estimated yaw at
// its own stamp, from a short yaw history.
//
// Gyro bias (measured with the test helper's unicycle, 60 s drives, IMU noise 0.0009 rad/s):
//   - With the simulated bias (~3.4e-5 rad/s = 7 deg/h) it hardly matters: rms yaw errors of
//     0.04-0.46 deg for all three modes, their order changing with the drive. One second of
//     still samples measures the bias only to ~6e-5 rad/s, no better than the bias itself;
//     every later stop adds to the estimate.
//   - With a 0.005 rad/s bias (a poorly calibrated gyro): "none" 16 deg, "stationary" 0.12
//     deg, "state" 0.05 deg.
//   - With a wrong nominal track (1 cm) "state" fails badly: while turning, the wheel omega
//     and the gyro disagree by the track error and the bias state takes that for a bias (90
//     deg yaw error after 60 s of circling, against 7 deg without). "stationary" learns only
//     at rest and is safe. Hence the default "stationary"; "state" only with calibrated
//     geometry.
//
// JP61 (jp61_fusion != "none"). The part reports an accumulated, unwrapped angle with an
// unknown zero point. Zero point: while the car stands still from the start, for
// jp61_calibration_s, offset = mean(reading - estimated yaw at the reading's stamp), which
// with the car at its initial pose is "average the readings, then yaw_jp61 = reading - zero +
// initial yaw"; if the car moves earlier the samples so far are used, and without any still
// sample the first reading is aligned with the estimate. Until then readings only calibrate.
// Each later reading: yaw_jp61 = wrapAngle(reading - offset) is compared with the estimated
// yaw at the reading's stamp minus jp61_group_delay_s (the part's 25 Hz low-pass lags its
// angle by ~6.4 ms), looked up in the yaw history, innovation = angleDiff(yaw_jp61, that).
//   adaptive: the field practice, yaw_fused = yaw_jp61 + alpha_odom * angleDiff(yaw_odom,
//     yaw_jp61) at the stamp, alpha_odom = 0.1 nearly static, 0.8 turning faster than 0.3
//     rad/s, 0.5 otherwise (from the filter's v and omega). The correction (1 - alpha) *
//     innovation is applied to the current yaw (a fixed-gain update; the covariance follows in
//     Joseph form with jp61_yaw_variance) and to the history since the stamp.
//   ekf_measurement: a Kalman yaw update with jp61_yaw_variance and the same innovation.
// Measured at 1 rad/s (test helper): mean yaw error 0.03 deg compensated, -0.91 deg when the
// reading is taken as the newest estimate's time (jp61_latency_compensation = false), -0.34
// deg without the group delay. Missing readings (I2C failures) simply do not update.
//
// Output: pose_covariance is the filter's x, y, yaw block, twist_covariance its v, omega
// block (vy: kLateralVelocityVariance). The command (onCommand) is not used: the process
// model is constant velocity.
//
// The wheel twist is a tick difference, the mean velocity over the encoder interval; it is
// fused at the interval's midpoint, where that mean is the velocity to second order.
//
// Stillness: when no tick changed for `still_time_s` the car stands still. Then (with
// zero_velocity_update) v = 0 and omega = 0 are fused as tight pseudo-measurements in place of
// the wheel twist: yaw does not drift at rest, and the gyro's reading at rest is its bias,
// which gyro_bias = "stationary" or "state" use. The JP61 zero point is calibrated during
// the first still period.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <variant>

#include "core/messages.h"
#include "core/params.h"
#include "core/sliding_queue.h"
#include "estimation/complementary_filter.h"
#include "estimation/estimator.h"
#include "estimation/jp61_fusion.h"
#include "estimation/planar_ekf.h"
#include "estimation/sensor_config.h"
#include "estimation/wheel_odometry.h"

namespace carbench::estimation {

struct EkfParams {
  double reorder_window_s = 0.02;
  double yaw_history_s = 0.5;
  double max_prediction_s = 0.2;

  double process_noise_xy = 1e-6;
  double process_noise_yaw = 1e-6;
  double process_noise_v = 0.2;
  double process_noise_omega = 0.5;

  SensorConfig odom0_config = makeSensorConfig({RlField::kVx, RlField::kVyaw});
  double odom0_linear_variance = 1e-4;
  double odom0_angular_variance = 0.0025;
  double odom0_pose_variance_xy = 1e-4;
  double odom0_pose_variance_yaw = 0.0025;
  double wheel_variance_per_m = 1e-4;

  SensorConfig imu0_config = makeSensorConfig({RlField::kVyaw});
  double imu0_angular_velocity_variance = 4e-4;

  std::string gyro_bias = "stationary";
  double initial_gyro_bias_std = 0.02;
  double process_noise_gyro_bias = 2.5e-13;
  ComplementaryFilterParams complementary;

  double still_time_s = 0.25;
  bool zero_velocity_update = true;
  double zero_velocity_variance = 1e-6;

  std::string jp61_fusion = "none";
  double jp61_calibration_s = 1.0;
  bool jp61_latency_compensation = true;
  double jp61_group_delay_s = 0.0064;
  double jp61_alpha_static = 0.1;
  double jp61_alpha_turning = 0.8;
  double jp61_alpha_default = 0.5;
  double jp61_turn_rate_rps = 0.3;
  double jp61_static_speed_mps = 0.01;
  double jp61_static_rate_rps = 0.02;
  double jp61_yaw_variance = 1e-4;

  template <class V>
  void visit(V& v) {
    v.num("reorder_window_s", reorder_window_s, {.unit = "s", .min = 0.0, .max = 0.5, .doc = "measurements are held until the newest stamp is this far past theirs, then processed in stamp order (0: in delivery order)"});
    v.num("yaw_history_s", yaw_history_s, {.unit = "s", .min = 0.05, .max = 10.0, .doc = "length of the estimated-yaw history a late JP61 reading is compared against (older readings are dropped)"});
    v.num("max_prediction_s", max_prediction_s, {.unit = "s", .min = 0.0, .max = 5.0, .doc = "estimate(now) predicts at most this far past the last measurement (then holds)"});
    v.num("process_noise_xy", process_noise_xy, {.unit = "m^2/s", .min = 0.0, .max = 10.0, .doc = "process noise density of x and y"});
    v.num("process_noise_yaw", process_noise_yaw, {.unit = "rad^2/s", .min = 0.0, .max = 10.0, .doc = "process noise density of yaw"});
    v.num("process_noise_v", process_noise_v, {.unit = "(m/s)^2/s", .min = 1e-9, .max = 100.0, .doc = "process noise density of v: 0.2 lets v change by ~0.045 m/s in 10 ms (a few m/s^2)"});
    v.num("process_noise_omega", process_noise_omega, {.unit = "(rad/s)^2/s", .min = 1e-9, .max = 100.0, .doc = "process noise density of omega: 0.5 lets omega change by ~0.05 rad/s in 5 ms (~10 rad/s^2)"});
    visitSensorConfig(v, "odom0_config", odom0_config, "wheel-odometry mask, 15 booleans in robot_localization order (x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az); supported x, y, yaw, vx, vy (a no-op: vy = 0 by the model), vyaw; default vx, vyaw");
    v.num("odom0_linear_variance", odom0_linear_variance, {.unit = "(m/s)^2", .min = 1e-12, .max = 100.0, .doc = "variance of the wheel-odometry v"});
    v.num("odom0_angular_variance", odom0_angular_variance, {.unit = "(rad/s)^2", .min = 1e-12, .max = 100.0, .doc = "variance of the wheel-odometry omega (the field: 0.05^2)"});
    v.num("odom0_pose_variance_xy", odom0_pose_variance_xy, {.unit = "m^2", .min = 1e-12, .max = 100.0, .doc = "variance of the wheel-odometry x and y, when odom0_config fuses them"});
    v.num("odom0_pose_variance_yaw", odom0_pose_variance_yaw, {.unit = "rad^2", .min = 1e-12, .max = 100.0, .doc = "variance of the wheel-odometry yaw, when odom0_config fuses it"});
    v.num("wheel_variance_per_m", wheel_variance_per_m, {.unit = "m^2/m", .min = 0.0, .max = 1.0, .doc = "odometry error model of the internal wheel odometry (only its pose, when fused, uses it)"});
    visitSensorConfig(v, "imu0_config", imu0_config, "IMU mask, 15 booleans in robot_localization order; supported vyaw (gyro z); default vyaw only");
    v.num("imu0_angular_velocity_variance", imu0_angular_velocity_variance, {.unit = "(rad/s)^2", .min = 0.0, .max = 100.0, .doc = "variance of the gyro z (the field: 0.02^2); 0: the variance the message carries"});
    v.choice("gyro_bias", gyro_bias, {"none", "stationary", "state"}, "gyro z bias: none; stationary: subtract the complementary filter's mean gyro over stationary windows; state: a sixth EKF state (random walk), observed at rest through the zero-velocity update and weakly through wheel odometry");
    v.num("initial_gyro_bias_std", initial_gyro_bias_std, {.unit = "rad/s", .min = 0.0, .max = 1.0, .doc = "gyro_bias = state: prior std of the bias (0.02 ~ 1 deg/s, an uncalibrated MPU6050)"});
    v.num("process_noise_gyro_bias", process_noise_gyro_bias, {.unit = "(rad/s)^2/s", .min = 0.0, .max = 1.0, .doc = "gyro_bias = state: random-walk density of the bias (the simulated IMU: (5e-7)^2)"});
    v.section("complementary", complementary);
    v.num("still_time_s", still_time_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "the car stands still when no encoder tick changed for this long (it is assumed still at reset)"});
    v.flag("zero_velocity_update", zero_velocity_update, "while still, fuse v = 0 and omega = 0 instead of the wheel twist");
    v.num("zero_velocity_variance", zero_velocity_variance, {.unit = "(m/s)^2, (rad/s)^2", .min = 1e-12, .max = 1.0, .doc = "variance of the zero-velocity pseudo-measurements"});
    v.choice("jp61_fusion", jp61_fusion, {"none", "adaptive", "ekf_measurement"}, "JP61 yaw: none; adaptive: yaw += (1 - alpha_odom) * angleDiff(yaw_jp61, yaw at the reading's stamp); ekf_measurement: a yaw measurement with jp61_yaw_variance (ekf_jp61 defaults to adaptive)");
    v.num("jp61_calibration_s", jp61_calibration_s, {.unit = "s", .min = 0.0, .max = 60.0, .doc = "zero-point calibration: average this long of JP61 readings while the car stands still at the start"});
    v.flag("jp61_latency_compensation", jp61_latency_compensation, "compare a JP61 reading with the estimated yaw at its stamp (minus jp61_group_delay_s); false: with the newest estimate when it arrives, as a node that ignores stamps does");
    v.num("jp61_group_delay_s", jp61_group_delay_s, {.unit = "s", .min = 0.0, .max = 0.5, .doc = "the JP61 low-passes its rate before integrating (25 Hz: 1/(2 pi 25 Hz) = 6.4 ms), so its angle lags its stamp by this"});
    v.num("jp61_alpha_static", jp61_alpha_static, {.unit = "", .min = 0.0, .max = 1.0, .doc = "adaptive: weight of the odometry yaw when nearly static"});
    v.num("jp61_alpha_turning", jp61_alpha_turning, {.unit = "", .min = 0.0, .max = 1.0, .doc = "adaptive: weight of the odometry yaw when |omega| > jp61_turn_rate_rps"});
    v.num("jp61_alpha_default", jp61_alpha_default, {.unit = "", .min = 0.0, .max = 1.0, .doc = "adaptive: weight of the odometry yaw otherwise"});
    v.num("jp61_turn_rate_rps", jp61_turn_rate_rps, {.unit = "rad/s", .min = 0.0, .max = 100.0, .doc = "adaptive: above this yaw rate the car is turning fast"});
    v.num("jp61_static_speed_mps", jp61_static_speed_mps, {.unit = "m/s", .min = 0.0, .max = 10.0, .doc = "adaptive: nearly static below this speed (and jp61_static_rate_rps)"});
    v.num("jp61_static_rate_rps", jp61_static_rate_rps, {.unit = "rad/s", .min = 0.0, .max = 10.0, .doc = "adaptive: nearly static below this yaw rate (and jp61_static_speed_mps)"});
    v.num("jp61_yaw_variance", jp61_yaw_variance, {.unit = "rad^2", .min = 1e-12, .max = 10.0, .doc = "variance of a calibrated JP61 yaw (ekf_measurement; adaptive uses it for the covariance only)"});
  }
};

// ekf_jp61: the same filter, JP61 fused adaptively by default.
struct EkfJp61Params : EkfParams {
  EkfJp61Params() { jp61_fusion = "adaptive"; }
};

// Reads EkfParams (or EkfJp61Params) from a component object, masks included, and checks the
// masks ask only for fields this filter can fuse. Errors name `source` and the key.
template <class P>
P readEkfParams(const core::Json* object, const std::string& source, const std::string& prefix);

// Measurements as the filter consumes them (the encoder messages become twists at enqueue).
struct TwistMeasurement {
  double stamp = 0.0;  // s, midpoint of the encoder interval
  double v = 0.0;      // m/s
  double omega = 0.0;  // rad/s
  bool still = false;  // no tick for still_time_s
};
struct PoseMeasurement {
  double stamp = 0.0;
  core::Pose2 pose;  // wheel-odometry pose
};
using EkfMeasurement = std::variant<TwistMeasurement, PoseMeasurement, core::Imu, core::YawAngle>;
double measurementStamp(const EkfMeasurement& m);

// The filter and everything it remembers; a value type, so estimate() can work on a copy.
class EkfCore {
 public:
  explicit EkfCore(const EkfParams& params);
  void reset(const core::Pose2& pose, double stamp);
  // Processes one measurement (in stamp order; an older one is applied at the filter time).
  void process(const EkfMeasurement& m);
  // The estimate predicted to `now` (never backwards, at most max_prediction_s ahead).
  core::Odometry output(double now) const;

  const PlanarEkf& filter() const { return ekf_; }
  const ComplementaryFilter& complementary() const { return cf_; }
  const Jp61ZeroPoint& jp61ZeroPoint() const { return zero_; }
  bool still() const { return still_; }
  // Measurements applied at the filter time because their stamp was older.
  std::int64_t lateMeasurements() const { return late_; }
  // JP61 readings dropped (older than the yaw history, or not finite).
  std::int64_t droppedYawReadings() const { return dropped_yaw_; }

 private:
  void advance(double stamp);
  void record();
  void onTwist(const TwistMeasurement& m);
  void onPose(const PoseMeasurement& m);
  void onImu(const core::Imu& m);
  void onYaw(const core::YawAngle& m);

  EkfParams params_;
  PlanarEkf::Vector q_;
  bool bias_state_ = false;
  bool bias_stationary_ = false;
  int jp61_mode_ = 0;  // 0 none, 1 adaptive, 2 ekf_measurement
  Jp61Weights weights_;
  PlanarEkf ekf_;
  ComplementaryFilter cf_;
  YawHistory history_;
  Jp61ZeroPoint zero_;
  bool still_ = true;
  std::int64_t late_ = 0;
  std::int64_t dropped_yaw_ = 0;
};

class EkfEstimator final : public Estimator {
 public:
  EkfEstimator(const CarNominal& car, const EkfParams& params);
  void reset(const core::Pose2& initial_pose, double stamp) override;
  void onEncoders(const core::WheelEncoders& msg) override;
  void onImu(const core::Imu& msg) override;
  void onYaw(const core::YawAngle& msg) override;
  core::Odometry estimate(double now) const override;

  const EkfParams& params() const { return params_; }
  // The filter with only the released measurements applied (the held ones are not).
  const EkfCore& core() const { return core_; }
  // Gyro z bias in use, rad/s: the state (gyro_bias = state), the stationary-window mean
  // (stationary) or 0, including the held measurements.
  double gyroBias() const;
  std::size_t heldMeasurements() const { return pending_.size(); }

 private:
  void push(EkfMeasurement m);
  void release();
  // core_ with the held measurements applied as well (ahead_, brought up to date).
  const EkfCore& withPending() const;

  EkfParams params_;
  WheelOdometry odometry_;
  bool fuse_pose_ = false;
  bool fuse_jp61_ = false;
  EkfCore core_;
  core::SlidingQueue<EkfMeasurement> pending_;
  // A cache for withPending(): while ahead_valid_, ahead_ is core_ with pending_[0,
  // ahead_count_) applied in order. A release moves that window, a measurement inserted inside
  // it or a reset invalidates it. The same measurements in the same order from the same state
  // give the same filter bit for bit, so estimates do not depend on the cache.
  mutable EkfCore ahead_;
  mutable std::size_t ahead_count_ = 0;
  mutable bool ahead_valid_ = false;
  double newest_stamp_ = -std::numeric_limits<double>::infinity();
  double last_motion_stamp_ = -std::numeric_limits<double>::infinity();
};

}  // namespace carbench::estimation

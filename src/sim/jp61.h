// The JP61 yaw-only gyro, modelled as the real part behaves: it reports one number, the
// accumulated yaw angle (a 32-bit float in degrees over I2C), with no rate and no
// acceleration. Inside, the rate about the sensor's z axis is band-limited (<= 25 Hz) and
// integrated; the output starts at an unknown zero-point offset at power-up, drifts slowly
// (< 0.5 deg/h on a quiet bench) and more under vibration, which the part cannot compensate
// for lack of an accelerometer. An I2C read can fail, returning nothing that period.
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "core/messages.h"
#include "core/random.h"
#include "sim/car_params.h"
#include "sim/sensor_timing.h"

namespace carbench::sim {

struct Jp61Params {
  SensorTiming timing{true, 50.0, 0.0, 0.0123};
  MountParams mount = SensorMounts{}.jp61;
  double bandwidth_hz = 25.0;
  double bias_max = 1.5e-6;
  double bias_walk = 5.0e-9;
  double scale_error = 0.0;
  double noise_std = 1.0e-4;
  double zero_offset_max_rad = 3.14159;
  double read_failure_prob = 0.0;
  double vibration_drift = 3.0e-7;
  double vibration_highpass_hz = 2.0;

  template <class V>
  void visit(V& v) {
    timing.visit(v);
    v.section("mount", mount);
    v.num("bandwidth_hz", bandwidth_hz, {.unit = "Hz", .min = 0.5, .max = 500, .doc = "first-order low-pass on the true rate before integration"});
    v.num("bias_max", bias_max, {.unit = "rad/s", .min = 0, .max = 1e-3, .doc = "power-up bias drawn uniformly in +-bias_max (1.5e-6 rad/s = 0.31 deg/h)"});
    v.num("bias_walk", bias_walk, {.unit = "rad/s/sqrt(s)", .min = 0, .max = 1e-4, .doc = "bias random walk"});
    v.num("scale_error", scale_error, {.unit = "", .min = -0.1, .max = 0.1, .doc = "fractional scale-factor error"});
    v.num("noise_std", noise_std, {.unit = "rad", .min = 0, .max = 0.1, .doc = "white noise on each reported angle"});
    v.num("zero_offset_max_rad", zero_offset_max_rad, {.unit = "rad", .min = 0, .max = 3.15, .doc = "power-up zero point drawn uniformly in +-this"});
    v.num("read_failure_prob", read_failure_prob, {.unit = "", .min = 0, .max = 1, .doc = "probability that one I2C read fails (no message that period)"});
    v.num("vibration_drift", vibration_drift, {.unit = "rad/s per (m/s^2)^2", .min = 0, .max = 1e-3, .doc = "yaw drift rate per unit of high-passed specific-force power (vibration rectification)"});
    v.num("vibration_highpass_hz", vibration_highpass_hz, {.unit = "Hz", .min = 0.1, .max = 100, .doc = "corner of the high-pass that separates vibration from manoeuvres"});
  }
};

class Jp61Model {
 public:
  Jp61Model(const Jp61Params& params, std::uint64_t seed);
  // Called every physics step with the true rate about the sensor's z axis and the true
  // specific force at the sensor.
  void integrate(double true_rate_z, const Eigen::Vector3d& specific_force, double dt);
  // One I2C read: nothing when the read fails.
  std::optional<core::YawAngle> read(double stamp);

  double zeroOffset() const { return offset_; }
  double bias() const { return bias_; }
  // Accumulated drift so far (bias + vibration), without the zero offset, in rad.
  double driftSoFar() const { return drift_; }
  // Mean high-passed specific-force power seen so far, (m/s^2)^2: how rough the ride was.
  double meanVibrationPower() const { return steps_ > 0 ? vibration_sum_ / steps_ : 0.0; }

 private:
  Jp61Params params_;
  core::RandomStream rng_;
  double offset_ = 0.0;
  double bias_ = 0.0;
  double rate_lp_ = 0.0;
  double angle_ = 0.0;  // integrated filtered rate (true part + errors)
  double drift_ = 0.0;
  Eigen::Vector3d accel_lp_ = Eigen::Vector3d::Zero();
  bool accel_init_ = false;
  double vibration_sum_ = 0.0;
  std::int64_t steps_ = 0;
};

}  // namespace carbench::sim

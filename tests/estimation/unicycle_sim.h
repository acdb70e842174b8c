// A test helper that stands in for the simulator: a unicycle follows a (v, omega) profile
// and produces the messages the estimators consume (encoder ticks through the true wheel
// geometry with ticks_per_rev quantisation, IMU gyro with bias and noise, JP61 accumulated
// yaw in float degrees with a zero offset and a low-passed rate, ground truth), each
// delivered after its latency. No MuJoCo.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "core/messages.h"
#include "core/se2.h"
#include "estimation/estimator.h"

namespace carbench::estimation::testing {

struct TrueCar {
  double left_radius_m = 0.0325;
  double right_radius_m = 0.0325;
  double track_m = 0.165;
  int ticks_per_rev = 1320;
};

struct SimOptions {
  TrueCar car;
  core::Pose2 start;
  double duration_s = 10.0;
  double step_s = 0.001;
  std::uint64_t seed = 1;

  bool encoders = true;
  double encoder_rate_hz = 100.0;
  double encoder_latency_s = 0.002;

  bool imu = true;
  double imu_rate_hz = 200.0;
  double imu_latency_s = 0.002;
  double gyro_bias = 0.0;       // rad/s on z
  double gyro_noise_std = 0.0;  // rad/s per sample
  double accel_noise_std = 0.0;

  bool jp61 = true;
  double jp61_rate_hz = 50.0;
  double jp61_latency_s = 0.0123;
  double jp61_offset_rad = 0.0;
  double jp61_noise_std = 0.0;
  double jp61_bandwidth_hz = 25.0;  // 0: no low-pass
  double jp61_failure_prob = 0.0;

  bool truth = true;
  double truth_rate_hz = 100.0;
};

// True body twist (v m/s, omega rad/s) at time t.
using Profile = std::function<std::pair<double, double>(double t)>;

struct Delivery {
  double time = 0.0;  // s, when the message reaches the estimator
  core::SensorMessage msg;
};

struct SimRun {
  std::vector<Delivery> deliveries;  // in delivery order
  double step_s = 0.001;
  std::vector<core::Pose2> truth;    // at every step, index = round(t / step_s)
  std::vector<double> truth_yaw_unwrapped;
  std::vector<double> truth_v, truth_omega;

  core::Pose2 truthAt(double t) const;
  double unwrappedYawAt(double t) const;
};

SimRun simulate(const SimOptions& options, const Profile& profile);

// The nominal geometry the estimator is told (defaults: the true car's nominal values).
CarNominal nominalCar();

// Delivers `run` to `est` in delivery order; every 1 / probe_rate_hz s (after the messages
// due by then) calls probe(now, est.estimate(now)). Ground truth only when it is wanted.
void replay(const SimRun& run, Estimator& est, double probe_rate_hz,
            const std::function<void(double now, const core::Odometry& estimate)>& probe);

// Replays and returns the final estimate at the run's end.
core::Odometry replayToEnd(const SimRun& run, Estimator& est);

}  // namespace carbench::estimation::testing

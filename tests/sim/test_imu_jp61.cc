// IMU and JP61: rates, latencies, noise statistics, drift, vibration and a calibrated turn.
#include <cmath>
#include <numeric>

#include "core/angles.h"
#include "fixture.h"

namespace carbench::sim {
namespace {

using core::degToRad;
using core::radToDeg;

class ImuJp61Test : public testing::MujocoTest {};

template <class T>
std::vector<std::pair<T, double>> collect(Simulator& s, double seconds) {
  std::vector<std::pair<T, double>> out;  // message, delivery time
  const core::Nanos end = s.now() + core::toNanos(seconds);
  while (s.now() < end) {
    s.step();
    for (auto& m : s.takeDelivered()) {
      if (auto* x = std::get_if<T>(&m)) out.emplace_back(*x, s.time());
    }
  }
  return out;
}

double stddev(const std::vector<double>& v) {
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (v.size() - 1));
}

TEST_F(ImuJp61Test, ImuRateLatencyAndNoise) {
  SimParams p = testing::quietParams();
  p.imu.gyro_bias_walk = 0.0;
  p.imu.accel_bias_walk = 0.0;
  Simulator s(p, 11);
  s.advance(0.5);  // settle
  s.takeDelivered();
  const auto samples = collect<core::Imu>(s, 10.0);
  ASSERT_NEAR(samples.size(), 2000.0, 2.0);
  std::vector<double> gz, gx, az;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& [m, delivered] = samples[i];
    EXPECT_NEAR(delivered - m.stamp, p.imu.timing.latency_s, 0.0011);
    if (i > 0) {
      EXPECT_NEAR(m.stamp - samples[i - 1].first.stamp, 0.005, 1e-9);
    }
    gz.push_back(m.angular_velocity.z());
    gx.push_back(m.angular_velocity.x());
    az.push_back(m.linear_acceleration.z());
  }
  EXPECT_NEAR(stddev(gz), p.imu.gyro_noise_std, 0.1 * p.imu.gyro_noise_std);
  EXPECT_NEAR(stddev(gx), p.imu.gyro_noise_std, 0.1 * p.imu.gyro_noise_std);
  EXPECT_NEAR(stddev(az), p.imu.accel_noise_std, 0.1 * p.imu.accel_noise_std);
  // At rest the accelerometer reads +g (specific force), plus its bias.
  const double mean_az = std::accumulate(az.begin(), az.end(), 0.0) / az.size();
  EXPECT_NEAR(mean_az, 9.81, 4 * p.imu.accel_bias_std);
}

TEST_F(ImuJp61Test, ImuScaleErrorAndMisalignment) {
  SimParams p = testing::quietParams();
  p.imu.gyro_noise_std = 0.0;
  p.imu.gyro_bias_std = 0.0;
  p.imu.gyro_bias_walk = 0.0;
  p.imu.gyro_scale_error = 0.02;
  Simulator s(p, 11);
  testing::driveFor(s, 0.0, 1.0, 2.0);
  s.takeDelivered();
  const auto samples = collect<core::Imu>(s, 0.1);
  const double truth = s.truth().angular_velocity.z();
  EXPECT_NEAR(samples.back().first.angular_velocity.z(), 1.02 * truth, 0.01);
  // A 0.1 rad pitch misalignment tilts gravity into the sensor x axis.
  SimParams q = testing::quietParams();
  q.imu.accel_noise_std = 0.0;
  q.imu.accel_bias_std = 0.0;
  q.imu.accel_bias_walk = 0.0;
  q.imu.misalign_pitch_rad = 0.1;
  Simulator s2(q, 11);
  s2.advance(0.5);
  s2.takeDelivered();
  const auto level = collect<core::Imu>(s2, 0.1).back().first;
  EXPECT_NEAR(level.linear_acceleration.x(), -9.81 * std::sin(0.1), 0.02);
}

TEST_F(ImuJp61Test, Jp61RateLatencyAndUnits) {
  SimParams p = testing::quietParams();
  Simulator s(p, 5);
  const auto readings = collect<core::YawAngle>(s, 2.0);
  ASSERT_NEAR(readings.size(), 100.0, 1.0);
  for (std::size_t i = 1; i < readings.size(); ++i) {
    EXPECT_NEAR(readings[i].first.stamp - readings[i - 1].first.stamp, 0.02, 1e-9);
    EXPECT_NEAR(readings[i].second - readings[i].first.stamp, 0.0123, 0.0011);
    // The value went through a 32-bit float of degrees.
    const double deg = radToDeg(readings[i].first.yaw);
    EXPECT_NEAR(deg, static_cast<double>(static_cast<float>(deg)), 1e-4);
  }
}

TEST_F(ImuJp61Test, Jp61ReadFailuresDropReadings) {
  SimParams p = testing::quietParams();
  p.jp61.read_failure_prob = 0.2;
  Simulator s(p, 5);
  const auto readings = collect<core::YawAngle>(s, 20.0);
  EXPECT_NEAR(readings.size(), 800.0, 60.0);
}

TEST_F(ImuJp61Test, Jp61StationaryDriftOverOneHourWithinBound) {
  // The model alone, at the physics step, on a quiet bench (1 simulated hour per seed).
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Jp61Params p;
    Jp61Model jp(p, seed);
    const double dt = 0.001;
    const Eigen::Vector3d gravity(0, 0, 9.81);
    const auto first = jp.read(0.0);
    ASSERT_TRUE(first.has_value());
    for (int i = 0; i < 3600 * 1000; ++i) jp.integrate(0.0, gravity, dt);
    const auto last = jp.read(3600.0);
    ASSERT_TRUE(last.has_value());
    const double drift_deg = radToDeg(last->yaw - first->yaw);
    EXPECT_LT(std::abs(drift_deg), 0.5) << "seed " << seed << ": bias drift must stay below 0.5 deg/h";
  }
}

TEST_F(ImuJp61Test, Jp61ZeroOffsetDiffersPerPowerUp) {
  Jp61Params p;
  Jp61Model a(p, 1), b(p, 2);
  EXPECT_GT(std::abs(a.zeroOffset() - b.zeroOffset()), 1e-3);
  EXPECT_LE(std::abs(a.zeroOffset()), p.zero_offset_max_rad);
}

// |JP61 yaw change - true yaw change| after driving a circle for `seconds`.
double jp61ErrorAfterCircle(const std::string& world, double seconds) {
  SimParams p = testing::quietParams(world);
  Simulator s(p, 21);
  s.advance(0.5);
  std::optional<double> first_reading;
  double last_reading = 0, yaw_unwrapped = 0, last_yaw = s.truth().pose.yaw;
  double first_truth = 0;
  core::PeriodicSchedule cmd(50.0, s.time());
  const core::Nanos end = s.now() + core::toNanos(seconds);
  while (s.now() < end) {
    if (cmd.due(s.now())) {
      cmd.advance();
      s.publish({s.time(), 0.3, 0.6});
    }
    s.step();
    const double yaw = s.truth().pose.yaw;
    yaw_unwrapped += core::angleDiff(yaw, last_yaw);
    last_yaw = yaw;
    for (auto& m : s.takeDelivered()) {
      if (auto* y = std::get_if<core::YawAngle>(&m)) {
        if (!first_reading) {
          first_reading = y->yaw;
          first_truth = yaw_unwrapped;  // close enough: the car has not started yet
        }
        last_reading = y->yaw;
      }
    }
  }
  s.publish({s.time(), 0.0, 0.0});
  s.advance(1.0);
  for (auto& m : s.takeDelivered()) {
    if (auto* y = std::get_if<core::YawAngle>(&m)) last_reading = y->yaw;
  }
  const double yaw = s.truth().pose.yaw;
  yaw_unwrapped += core::angleDiff(yaw, last_yaw);
  return std::abs((last_reading - *first_reading) - (yaw_unwrapped - first_truth));
}

TEST_F(ImuJp61Test, Jp61DriftsMoreOnCobblestonesThanOnTheFlat) {
  const double flat = jp61ErrorAfterCircle("flat", 30.0);
  const double rough = jp61ErrorAfterCircle("rough", 30.0);
  EXPECT_GT(rough, 3 * flat + degToRad(0.05));
  std::cout << "flat " << radToDeg(flat) << " deg, rough " << radToDeg(rough) << " deg\n";
}

TEST_F(ImuJp61Test, Jp61NinetyDegreeTurnAfterZeroPointCalibration) {
  SimParams p = testing::quietParams();
  Simulator s(p, 9);
  // Zero-point calibration: average the readings while the car stands still.
  std::vector<double> still;
  const core::Nanos calib_end = core::toNanos(2.0);
  while (s.now() < calib_end) {
    s.step();
    for (auto& m : s.takeDelivered()) {
      if (auto* y = std::get_if<core::YawAngle>(&m); y && y->stamp > 0.5) still.push_back(y->yaw);
    }
  }
  ASSERT_GT(still.size(), 50u);
  const double zero = std::accumulate(still.begin(), still.end(), 0.0) / still.size();
  const double yaw0 = s.truth().pose.yaw;
  // Turn in place by about 90 degrees, then stop and settle.
  // Stop early by what the command chain (transport, driver tick, motor lag) still turns.
  while (core::angleDiff(s.truth().pose.yaw, yaw0) < core::kPi / 2 - 0.1) {
    s.publish({s.time(), 0.0, 0.8});
    s.advance(0.02);
  }
  s.publish({s.time(), 0.0, 0.0});
  double reading = 0;
  const core::Nanos settle_end = s.now() + core::toNanos(1.5);
  while (s.now() < settle_end) {
    s.step();
    for (auto& m : s.takeDelivered()) {
      if (auto* y = std::get_if<core::YawAngle>(&m)) reading = y->yaw;
    }
  }
  const double turned_truth = core::angleDiff(s.truth().pose.yaw, yaw0);
  EXPECT_NEAR(turned_truth, core::kPi / 2, degToRad(5));
  EXPECT_NEAR(radToDeg(reading - zero), radToDeg(turned_truth), 1.0);
}

}  // namespace
}  // namespace carbench::sim

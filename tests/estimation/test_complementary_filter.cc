#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "core/random.h"
#include "estimation/complementary_filter.h"

namespace carbench::estimation {
namespace {

constexpr double kG = 9.80665;

core::Imu imuSample(double stamp, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  core::Imu m;
  m.stamp = stamp;
  m.angular_velocity = w;
  m.linear_acceleration = a;
  return m;
}

TEST(ComplementaryFilter, StationaryWindowEstimatesTheBias) {
  ComplementaryFilter cf;
  core::RandomStream rng(7, "cf");
  const Eigen::Vector3d bias(0.01, -0.02, 0.003);
  // Just over 1 s at 200 Hz: two 0.5 s windows.
  for (int i = 0; i <= 202; ++i) {
    const Eigen::Vector3d noise(0.0009 * rng.normal(), 0.0009 * rng.normal(), 0.0009 * rng.normal());
    cf.update(imuSample(0.005 * i, bias + noise, {0.0, 0.0, kG}));
  }
  ASSERT_TRUE(cf.hasBias());
  EXPECT_EQ(cf.biasWindows(), 2);
  // 200 samples of 0.0009 rad/s noise: 6.4e-5 rad/s std of the mean.
  EXPECT_NEAR(cf.gyroBias().x(), bias.x(), 3e-4);
  EXPECT_NEAR(cf.gyroBias().y(), bias.y(), 3e-4);
  EXPECT_NEAR(cf.gyroBias().z(), bias.z(), 3e-4);
  // The bias-corrected yaw barely moved while still.
  EXPECT_NEAR(cf.yaw(), 0.0, 0.02);
}

TEST(ComplementaryFilter, NoBiasFromShortOrMovingWindows) {
  ComplementaryFilter cf;
  double t = 0.0;
  // 0.4 s still (shorter than the window), then turning at 0.5 rad/s, then 0.4 s still.
  for (int i = 0; i < 80; ++i, t += 0.005) cf.update(imuSample(t, {0, 0, 0.01}, {0, 0, kG}));
  EXPECT_TRUE(cf.stationary());
  for (int i = 0; i < 200; ++i, t += 0.005) cf.update(imuSample(t, {0, 0, 0.5}, {0, 0.3 * 0.5, kG}));
  EXPECT_FALSE(cf.stationary());
  for (int i = 0; i < 80; ++i, t += 0.005) cf.update(imuSample(t, {0, 0, 0.01}, {0, 0, kG}));
  EXPECT_FALSE(cf.hasBias());
  // A strong acceleration is not stationary either (|a| is tested, so a horizontal
  // acceleration must be large to show).
  EXPECT_FALSE(cf.isStationarySample({0, 0, 0}, {4.0, 0, kG}));
  EXPECT_FALSE(cf.isStationarySample({0, 0, 0}, {0, 0, kG + 1.0}));
  EXPECT_TRUE(cf.isStationarySample({0, 0, 0.05}, {0.2, 0, kG}));
  EXPECT_FALSE(cf.isStationarySample({0, 0, 0.15}, {0, 0, kG}));
}

TEST(ComplementaryFilter, StillHintBlocksTheBiasWindow) {
  ComplementaryFilter cf;
  // The IMU looks still (a slow 0.05 rad/s turn passes the 0.1 rad/s test), but the encoders
  // say the car moves: no bias from it.
  for (int i = 0; i <= 400; ++i) cf.update(imuSample(0.005 * i, {0, 0, 0.05}, {0, 0, kG}), false);
  EXPECT_FALSE(cf.hasBias());
  for (int i = 401; i <= 600; ++i) cf.update(imuSample(0.005 * i, {0, 0, 0.05}, {0, 0, kG}), true);
  EXPECT_TRUE(cf.hasBias());
  EXPECT_NEAR(cf.gyroBias().z(), 0.05, 1e-12);
}

TEST(ComplementaryFilter, EveryStopImprovesTheEstimate) {
  ComplementaryFilter cf;
  double t = 0.0;
  for (int stop = 0; stop < 3; ++stop) {
    for (int i = 0; i < 120; ++i, t += 0.005) cf.update(imuSample(t, {0, 0, 0.002}, {0, 0, kG}));
    for (int i = 0; i < 100; ++i, t += 0.005) cf.update(imuSample(t, {0, 0, 0.6}, {0, 0, kG}));
  }
  EXPECT_EQ(cf.biasWindows(), 3);
  EXPECT_NEAR(cf.gyroBias().z(), 0.002, 1e-12);
}

TEST(ComplementaryFilter, AttitudeFromGravityAndYawFromGyro) {
  ComplementaryFilter cf;
  const double roll = 0.1, pitch = -0.05;
  // Gravity in a sensor rolled by `roll` and pitched by `pitch` (ZYX): f = R^T (0, 0, g).
  const Eigen::Vector3d f(-std::sin(pitch) * kG, std::sin(roll) * std::cos(pitch) * kG,
                          std::cos(roll) * std::cos(pitch) * kG);
  // Turning at 0.2 rad/s about the vertical, which the tilted sensor sees along f.
  const Eigen::Vector3d w = 0.2 * f.normalized();
  for (int i = 0; i <= 2000; ++i) cf.update(imuSample(0.005 * i, w, f));
  EXPECT_NEAR(cf.roll(), roll, 0.01);
  EXPECT_NEAR(cf.pitch(), pitch, 0.01);
  EXPECT_NEAR(core::angleDiff(cf.yaw(), 2.0), 0.0, 0.01);
}

}  // namespace
}  // namespace carbench::estimation

#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "estimation/kinematics.h"
#include "estimation/unicycle_sim.h"
#include "estimation/wheel_odometry.h"

namespace carbench::estimation {
namespace {

using core::kPi;

core::WheelEncoders encoders(double stamp, std::int64_t left, std::int64_t right) {
  core::WheelEncoders m;
  m.stamp = stamp;
  m.ticks = {left, right};
  m.ticks_per_rev = 1320;
  return m;
}

TEST(Kinematics, TicksToDistance) {
  EXPECT_DOUBLE_EQ(ticksToDistance(1320, 0.0325, 1320), 2.0 * kPi * 0.0325);
  EXPECT_DOUBLE_EQ(ticksToDistance(-660, 0.0325, 1320), -kPi * 0.0325);
}

TEST(Kinematics, BodyIncrementAndTwistAreInverse) {
  const BodyIncrement inc = bodyIncrement(0.10, 0.14, 0.2);
  EXPECT_DOUBLE_EQ(inc.distance_m, 0.12);
  EXPECT_DOUBLE_EQ(inc.yaw_rad, 0.2);
  const WheelSpeeds w = wheelSpeedsFromTwist(0.3, -0.5, 0.165);
  const BodyTwist t = twistFromWheelSpeeds(w.left_mps, w.right_mps, 0.165);
  EXPECT_NEAR(t.v, 0.3, 1e-15);
  EXPECT_NEAR(t.omega, -0.5, 1e-15);
}

TEST(Kinematics, ArcQuarterCircleIsExact) {
  const double r = 0.7;
  const core::Pose2 p = integrateArc({1.0, 2.0, 0.0}, r * kPi / 2.0, kPi / 2.0);
  EXPECT_NEAR(p.x, 1.0 + r, 1e-12);
  EXPECT_NEAR(p.y, 2.0 + r, 1e-12);
  EXPECT_NEAR(p.yaw, kPi / 2.0, 1e-12);
}

TEST(Kinematics, ArcOfManySmallStepsEqualsOneArc) {
  core::Pose2 many{0.0, 0.0, 3.0};
  for (int i = 0; i < 1000; ++i) many = integrateArc(many, 0.002, 0.004);
  const core::Pose2 one = integrateArc({0.0, 0.0, 3.0}, 2.0, 4.0);
  EXPECT_NEAR(many.x, one.x, 1e-10);
  EXPECT_NEAR(many.y, one.y, 1e-10);
  EXPECT_NEAR(core::angleDiff(many.yaw, one.yaw), 0.0, 1e-10);
}

TEST(Kinematics, ArcIsContinuousAtZeroTurn) {
  const core::Pose2 straight = integrateArc({0, 0, 0.3}, 1.0, 0.0);
  const core::Pose2 almost = integrateArc({0, 0, 0.3}, 1.0, 1e-7);
  EXPECT_NEAR(straight.x, std::cos(0.3), 1e-15);
  EXPECT_NEAR(straight.y, std::sin(0.3), 1e-15);
  EXPECT_NEAR(almost.x, straight.x, 1e-7);
  EXPECT_NEAR(almost.y, straight.y, 1e-7);
  EXPECT_NEAR(sinc(1e-5), std::sin(1e-5) / 1e-5, 1e-15);
  EXPECT_DOUBLE_EQ(sinc(0.0), 1.0);
}

TEST(WheelOdometry, StraightBothWheelsSameTicks) {
  const CarNominal car;
  WheelOdometry odo(car, 1e-4);
  odo.reset({}, 0.0);
  EXPECT_FALSE(odo.update(encoders(0.0, 100, 200)).has_value());  // baseline only
  // 10 samples of 33 ticks each on both wheels.
  for (int i = 1; i <= 10; ++i) ASSERT_TRUE(odo.update(encoders(0.01 * i, 100 + 33 * i, 200 + 33 * i)).has_value());
  const double angle = 2.0 * kPi * 330.0 / 1320.0;
  EXPECT_NEAR(odo.pose().x, car.wheel_radius_m * angle, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-15);
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-15);
  EXPECT_NEAR(odo.twist().v, car.wheel_radius_m * 2.0 * kPi * 33.0 / 1320.0 / 0.01, 1e-9);
  EXPECT_NEAR(odo.twist().omega, 0.0, 1e-12);
}

TEST(WheelOdometry, InPlaceRotation) {
  const CarNominal car;
  WheelOdometry odo(car, 1e-4);
  odo.reset({0.5, -0.2, 0.0}, 0.0);
  odo.update(encoders(0.0, 0, 0));
  for (int i = 1; i <= 20; ++i) odo.update(encoders(0.01 * i, -10 * i, 10 * i));
  const double wheel_m = car.wheel_radius_m * 2.0 * kPi * 200.0 / 1320.0;
  EXPECT_NEAR(odo.pose().x, 0.5, 1e-12);
  EXPECT_NEAR(odo.pose().y, -0.2, 1e-12);
  EXPECT_NEAR(odo.pose().yaw, core::wrapAngle(2.0 * wheel_m / car.track_m), 1e-12);
  EXPECT_GT(odo.twist().omega, 0.0);
  EXPECT_NEAR(odo.twist().v, 0.0, 1e-12);
}

TEST(WheelOdometry, StaleAndRepeatedSamplesAreIgnored) {
  WheelOdometry odo(CarNominal{}, 1e-4);
  odo.reset({}, 0.0);
  odo.update(encoders(0.00, 0, 0));
  odo.update(encoders(0.01, 10, 10));
  const core::Pose2 p = odo.pose();
  EXPECT_FALSE(odo.update(encoders(0.01, 20, 20)).has_value());
  EXPECT_FALSE(odo.update(encoders(0.005, 30, 30)).has_value());
  EXPECT_DOUBLE_EQ(odo.pose().x, p.x);
}

TEST(WheelOdometry, CovarianceGrowsWithDistanceOnly) {
  WheelOdometry odo(CarNominal{}, 1e-4);
  odo.reset({}, 0.0);
  odo.update(encoders(0.0, 0, 0));
  for (int i = 1; i <= 50; ++i) odo.update(encoders(0.01 * i, 0, 0));
  EXPECT_EQ(odo.poseCovariance().norm(), 0.0);  // standing still adds nothing
  double last_trace = 0.0;
  for (int i = 51; i <= 200; ++i) {
    odo.update(encoders(0.01 * i, 20 * (i - 50), 21 * (i - 50)));
    const double trace = odo.poseCovariance().trace();
    EXPECT_GT(trace, last_trace);
    last_trace = trace;
  }
  // Per wheel: var = k |d|; yaw var = (var_l + var_r) / track^2.
  const double dl = ticksToDistance(20 * 150, 0.0325, 1320), dr = ticksToDistance(21 * 150, 0.0325, 1320);
  EXPECT_NEAR(odo.poseCovariance()(2, 2), 1e-4 * (dl + dr) / (0.165 * 0.165), 1e-12);
  EXPECT_GT(odo.twistCovariance()(0, 0), 0.0);
  EXPECT_GT(odo.twistCovariance()(2, 2), 0.0);
}

TEST(WheelOdometry, EstimatePredictsForwardAlongTheArc) {
  WheelOdometryEstimator est(CarNominal{}, WheelOdometryParams{});
  est.reset({}, 0.0);
  est.onEncoders(encoders(0.00, 0, 0));
  est.onEncoders(encoders(0.01, 20, 20));
  const core::Odometry now = est.estimate(0.01);
  const core::Odometry later = est.estimate(0.11);
  EXPECT_NEAR(later.pose.x - now.pose.x, now.linear_x * 0.1, 1e-12);
  EXPECT_GT(later.pose_covariance(0, 0), now.pose_covariance(0, 0));
  // Never more than max_prediction_s ahead, never backwards.
  EXPECT_NEAR(est.estimate(100.0).pose.x, est.estimate(0.01 + 0.2).pose.x, 1e-12);
  EXPECT_DOUBLE_EQ(est.estimate(0.0).pose.x, now.pose.x);
}

// The true left wheel is 1.5 mm larger than the nominal one. Driven straight (truth), the
// left wheel turns fewer ticks; through the nominal geometry the odometry sees a left turn of
// d * (1 - r / (r + 1.5 mm)) / track after distance d.
TEST(WheelOdometry, LeftRadiusErrorGivesTheExpectedHeadingError) {
  testing::SimOptions o;
  o.car.left_radius_m = 0.0325 + 0.0015;
  o.duration_s = 5.0;
  o.imu = o.jp61 = o.truth = false;
  const double v = 0.2;
  const testing::SimRun run = testing::simulate(o, [&](double) { return std::pair{v, 0.0}; });
  WheelOdometryEstimator est(testing::nominalCar(), WheelOdometryParams{});
  est.reset({}, 0.0);
  const core::Odometry e = testing::replayToEnd(run, est);
  const double d = v * o.duration_s;
  const double expected_yaw = d * (1.0 - 0.0325 / 0.034) / 0.165;
  // One tick of quantisation on one wheel: 2 pi r / 1320 / track = 0.00094 rad.
  EXPECT_NEAR(e.pose.yaw, expected_yaw, 0.0015) << "expected " << expected_yaw;
  EXPECT_NEAR(run.truthAt(o.duration_s).yaw, 0.0, 1e-12);
  // And the other way round (README): equal wheel speeds through the nominal geometry curve
  // the true car right at (v / r) * 1.5 mm / track.
  const double omega_wheel = v / 0.0325;
  const BodyTwist true_twist = twistFromWheelSpeeds(omega_wheel * 0.034, omega_wheel * 0.0325, 0.165);
  EXPECT_NEAR(true_twist.omega, -omega_wheel * 0.0015 / 0.165, 1e-12);
}

}  // namespace
}  // namespace carbench::estimation

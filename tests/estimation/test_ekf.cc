#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/angles.h"
#include "core/random.h"
#include "estimation/ekf.h"
#include "estimation/unicycle_sim.h"
#include "support/allocation_counter.h"

namespace carbench::estimation {
namespace {

using testing::SimOptions;
using testing::SimRun;

struct Errors {
  double max_pos = 0.0;
  double max_yaw = 0.0;
  double final_pos = 0.0;
  double final_yaw = 0.0;
};

Errors track(const SimRun& run, Estimator& est, double from_t = 0.0) {
  Errors e;
  testing::replay(run, est, 50.0, [&](double now, const core::Odometry& o) {
    const core::Pose2 t = run.truthAt(now);
    const double pos = std::hypot(o.pose.x - t.x, o.pose.y - t.y);
    const double yaw = std::abs(core::angleDiff(o.pose.yaw, t.yaw));
    if (now >= from_t) {
      e.max_pos = std::max(e.max_pos, pos);
      e.max_yaw = std::max(e.max_yaw, yaw);
    }
    e.final_pos = pos;
    e.final_yaw = yaw;
  });
  return e;
}

// Still for `still_s`, then (v, omega).
testing::Profile stillThen(double still_s, double v, double omega) {
  return [=](double t) { return t < still_s ? std::pair{0.0, 0.0} : std::pair{v, omega}; };
}

TEST(Ekf, PerfectInputsFollowACircle) {
  SimOptions o;
  o.duration_s = 20.0;
  o.start = {1.0, -0.5, 0.4};
  const SimRun run = testing::simulate(o, stillThen(0.5, 0.3, 0.5));
  EkfEstimator ekf(testing::nominalCar(), EkfParams{});
  ekf.reset(o.start, 0.0);
  const Errors e = track(run, ekf);
  EXPECT_LT(e.max_pos, 0.01);
  EXPECT_LT(e.max_yaw, core::degToRad(0.5));
  const core::Odometry last = ekf.estimate(o.duration_s);
  EXPECT_NEAR(last.linear_x, 0.3, 0.01);
  EXPECT_NEAR(last.angular_z, 0.5, 0.01);
  EXPECT_EQ(last.frame, core::Frame::kOdom);
  // Covariance from the filter: symmetric, positive, grown since the start.
  EXPECT_TRUE(last.pose_covariance.isApprox(last.pose_covariance.transpose()));
  EXPECT_GT(last.pose_covariance(0, 0), 1e-9);
  EXPECT_GT(last.twist_covariance(0, 0), 0.0);
  EXPECT_GT(last.twist_covariance(2, 2), 0.0);
}

TEST(Ekf, EstimateIsPredictedToNow) {
  SimOptions o;
  o.duration_s = 3.0;
  const SimRun run = testing::simulate(o, stillThen(0.5, 0.4, 0.0));
  EkfEstimator ekf(testing::nominalCar(), EkfParams{});
  ekf.reset({}, 0.0);
  testing::replayToEnd(run, ekf);
  const double x0 = ekf.estimate(3.0).pose.x;
  EXPECT_NEAR(ekf.estimate(3.05).pose.x - x0, 0.4 * 0.05, 1e-3);
  // Held measurements are applied in the estimate: nothing lags by the reorder window.
  EXPECT_GT(ekf.heldMeasurements(), 0u);
  EXPECT_NEAR(x0, run.truthAt(3.0).x, 0.005);
}

// A large gyro bias (0.02 rad/s, an uncalibrated MPU6050) with wheel odometry: the bias is
// found while the car stands still (zero-velocity update) and the yaw stays right.
TEST(Ekf, BiasedGyroWithOdometryConverges) {
  SimOptions o;
  o.duration_s = 40.0;
  o.gyro_bias = 0.02;
  o.gyro_noise_std = 0.0009;
  o.seed = 3;
  const SimRun run = testing::simulate(o, stillThen(2.0, 0.3, 0.3));

  EkfParams none;
  none.gyro_bias = "none";
  EkfParams stationary;
  stationary.gyro_bias = "stationary";
  EkfParams state;
  state.gyro_bias = "state";

  EkfEstimator e_none(testing::nominalCar(), none), e_stat(testing::nominalCar(), stationary),
      e_state(testing::nominalCar(), state);
  for (auto* e : {&e_none, &e_stat, &e_state}) e->reset({}, 0.0);
  const Errors err_none = track(run, e_none);
  const Errors err_stat = track(run, e_stat);
  const Errors err_state = track(run, e_state);

  EXPECT_NEAR(e_stat.gyroBias(), 0.02, 2e-4);
  EXPECT_NEAR(e_state.gyroBias(), 0.02, 1e-3);
  EXPECT_LT(err_stat.final_yaw, core::degToRad(1.0));
  EXPECT_LT(err_state.final_yaw, core::degToRad(1.0));
  // Without bias handling the gyro (weighted ~6:1 against the wheels) drags the yaw.
  EXPECT_GT(err_none.final_yaw, core::degToRad(10.0));
}

// Through the bias state alone (no stop to learn it at): the difference between the gyro and
// the wheel odometry observes the bias, slowly.
TEST(Ekf, BiasStateConvergesWhileDriving) {
  SimOptions o;
  o.duration_s = 120.0;
  o.gyro_bias = 0.02;
  o.gyro_noise_std = 0.0009;
  const SimRun run = testing::simulate(o, [](double t) { return std::pair{0.3, 0.4 * std::sin(0.2 * t)}; });
  EkfParams p;
  p.gyro_bias = "state";
  p.zero_velocity_update = false;
  EkfEstimator ekf(testing::nominalCar(), p);
  ekf.reset({}, 0.0);
  testing::replayToEnd(run, ekf);
  EXPECT_NEAR(ekf.gyroBias(), 0.02, 2e-3);
  EXPECT_LT(ekf.estimate(o.duration_s).twist_covariance(2, 2), 4e-4);
}

// Why the bias state is not the default: with a wrong nominal track, the wheel omega and the
// gyro disagree whenever the car turns, and the bias state takes the difference for a bias.
TEST(Ekf, BiasStateAbsorbsATrackError) {
  SimOptions o;
  o.duration_s = 60.0;
  o.car.track_m = 0.175;
  o.gyro_noise_std = 0.0009;
  o.gyro_bias = 3.4e-5;
  o.jp61 = false;
  const SimRun run = testing::simulate(o, stillThen(1.0, 0.3, 0.5));
  EkfParams stationary;
  EkfParams state;
  state.gyro_bias = "state";
  EkfEstimator a(testing::nominalCar(), stationary), b(testing::nominalCar(), state);
  a.reset({}, 0.0);
  b.reset({}, 0.0);
  const double yaw_true = run.unwrappedYawAt(o.duration_s);
  const double err_stationary = std::abs(core::angleDiff(testing::replayToEnd(run, a).pose.yaw, yaw_true));
  const double err_state = std::abs(core::angleDiff(testing::replayToEnd(run, b).pose.yaw, yaw_true));
  EXPECT_LT(err_stationary, core::degToRad(10.0));
  EXPECT_GT(err_state, 3.0 * err_stationary);
  EXPECT_LT(b.gyroBias(), -0.01);  // about -(0.175 / 0.165 - 1) * 0.5 * (wheel weight)
}

TEST(Ekf, ImuMaskAllFalseIgnoresTheImu) {
  SimOptions o;
  o.duration_s = 10.0;
  o.gyro_bias = 1.0;  // a gyro that would ruin the yaw if it were used
  const SimRun with_imu = testing::simulate(o, stillThen(0.5, 0.3, 0.4));
  o.imu = false;
  const SimRun without_imu = testing::simulate(o, stillThen(0.5, 0.3, 0.4));
  EkfParams p;
  p.imu0_config = SensorConfig{};
  EkfEstimator a(testing::nominalCar(), p), b(testing::nominalCar(), p);
  a.reset({}, 0.0);
  b.reset({}, 0.0);
  const core::Odometry ea = testing::replayToEnd(with_imu, a);
  const core::Odometry eb = testing::replayToEnd(without_imu, b);
  EXPECT_NEAR(ea.pose.x, eb.pose.x, 1e-9);
  EXPECT_NEAR(ea.pose.y, eb.pose.y, 1e-9);
  EXPECT_NEAR(ea.pose.yaw, eb.pose.yaw, 1e-9);
  EXPECT_NEAR(core::angleDiff(ea.pose.yaw, with_imu.truthAt(10.0).yaw), 0.0, core::degToRad(1.0));
}

TEST(Ekf, OdometryMaskWithoutVyawTakesYawFromTheGyro) {
  SimOptions o;
  o.duration_s = 10.0;
  o.car.track_m = 0.175;  // nominal 0.165: wheel odometry over-reads turns by 6 %
  const SimRun run = testing::simulate(o, stillThen(0.5, 0.3, 0.6));
  EkfParams gyro_only;
  gyro_only.odom0_config = makeSensorConfig({RlField::kVx});
  EkfParams wheels_only;
  wheels_only.imu0_config = SensorConfig{};
  EkfEstimator a(testing::nominalCar(), gyro_only), b(testing::nominalCar(), wheels_only);
  a.reset({}, 0.0);
  b.reset({}, 0.0);
  const double yaw_true = run.unwrappedYawAt(10.0);
  EXPECT_NEAR(core::angleDiff(testing::replayToEnd(run, a).pose.yaw, yaw_true), 0.0, core::degToRad(0.5));
  // Wheels only: the yaw over-reads by track_true / track_nominal.
  EXPECT_NEAR(core::angleDiff(testing::replayToEnd(run, b).pose.yaw, yaw_true), (0.175 / 0.165 - 1.0) * 0.6 * 9.5,
              core::degToRad(1.0));
}

// imu0_angular_velocity_variance = 0 takes the variance the message carries (here the true,
// small gyro noise): the gyro then outweighs the wheels, whose track is wrong.
TEST(Ekf, ImuVarianceFromTheMessage) {
  SimOptions o;
  o.duration_s = 10.0;
  o.car.track_m = 0.175;
  o.gyro_noise_std = 0.0009;
  o.jp61 = false;
  const SimRun run = testing::simulate(o, stillThen(0.5, 0.3, 0.6));
  EkfParams from_message;
  from_message.imu0_angular_velocity_variance = 0.0;
  EkfEstimator a(testing::nominalCar(), EkfParams{}), b(testing::nominalCar(), from_message);
  a.reset({}, 0.0);
  b.reset({}, 0.0);
  const double yaw_true = run.unwrappedYawAt(o.duration_s);
  const double err_default = std::abs(core::angleDiff(testing::replayToEnd(run, a).pose.yaw, yaw_true));
  const double err_message = std::abs(core::angleDiff(testing::replayToEnd(run, b).pose.yaw, yaw_true));
  EXPECT_LT(err_message, core::degToRad(0.1));
  EXPECT_GT(err_default, 3.0 * err_message);
}

TEST(Ekf, OdometryPoseFusionIsSupported) {
  SimOptions o;
  o.duration_s = 10.0;
  const SimRun run = testing::simulate(o, stillThen(0.5, 0.3, 0.3));
  EkfParams p;
  p.odom0_config = makeSensorConfig({RlField::kX, RlField::kY, RlField::kYaw, RlField::kVx, RlField::kVyaw});
  EkfEstimator ekf(testing::nominalCar(), p);
  ekf.reset({}, 0.0);
  const Errors e = track(run, ekf);
  EXPECT_LT(e.max_pos, 0.01);
  EXPECT_LT(e.max_yaw, core::degToRad(0.5));
}

// Messages delayed by random extra amounts (up to 10 ms on top of their latency) arrive out of
// stamp order; within the 20 ms window the filter still processes them in stamp order and
// ends where stamp-ordered delivery ends.
TEST(Ekf, OutOfOrderStampsWithinTheWindowAreReordered) {
  SimOptions o;
  o.duration_s = 8.0;
  o.gyro_noise_std = 0.0009;
  o.jp61 = false;
  const SimRun run = testing::simulate(o, [](double t) { return std::pair{t < 0.5 ? 0.0 : 0.3, 0.8 * std::sin(t)}; });
  std::vector<core::SensorMessage> by_stamp;
  std::vector<std::pair<double, core::SensorMessage>> shuffled;
  core::RandomStream rng(11, "shuffle");
  for (const auto& d : run.deliveries) {
    by_stamp.push_back(d.msg);
    shuffled.emplace_back(d.time + rng.uniform(0.0, 0.010), d.msg);
  }
  auto stamp = [](const core::SensorMessage& m) { return std::visit([](const auto& x) { return x.stamp; }, m); };
  std::stable_sort(by_stamp.begin(), by_stamp.end(), [&](const auto& a, const auto& b) { return stamp(a) < stamp(b); });
  std::stable_sort(shuffled.begin(), shuffled.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  int out_of_order = 0;
  for (std::size_t i = 1; i < shuffled.size(); ++i) out_of_order += stamp(shuffled[i].second) < stamp(shuffled[i - 1].second);
  ASSERT_GT(out_of_order, 100);

  EkfEstimator in_order(testing::nominalCar(), EkfParams{}), reordered(testing::nominalCar(), EkfParams{});
  EkfParams no_window_params;
  no_window_params.reorder_window_s = 0.0;
  EkfEstimator no_window(testing::nominalCar(), no_window_params);
  for (auto* e : {&in_order, &reordered, &no_window}) e->reset({}, 0.0);
  for (const auto& m : by_stamp) estimation::deliver(in_order, m);
  for (const auto& [t, m] : shuffled) {
    estimation::deliver(reordered, m);
    estimation::deliver(no_window, m);
  }
  const core::Odometry a = in_order.estimate(8.0), b = reordered.estimate(8.0), c = no_window.estimate(8.0);
  EXPECT_NEAR(a.pose.x, b.pose.x, 1e-6);
  EXPECT_NEAR(a.pose.y, b.pose.y, 1e-6);
  EXPECT_NEAR(core::angleDiff(a.pose.yaw, b.pose.yaw), 0.0, 1e-6);
  EXPECT_EQ(reordered.core().lateMeasurements(), 0);
  // Without a window the late ones are applied at the filter time: counted, harmless.
  EXPECT_GT(no_window.core().lateMeasurements(), 100);
  EXPECT_NEAR(c.pose.x, a.pose.x, 0.02);
  EXPECT_NEAR(c.pose.y, a.pose.y, 0.02);
  EXPECT_NEAR(core::angleDiff(c.pose.yaw, a.pose.yaw), 0.0, core::degToRad(1.0));
  const core::Pose2 truth = run.truthAt(8.0);
  EXPECT_NEAR(a.pose.x, truth.x, 0.01);
  EXPECT_NEAR(a.pose.y, truth.y, 0.01);
}

TEST(Ekf, VeryLateAndBrokenMessagesAreHarmless) {
  EkfEstimator ekf(testing::nominalCar(), EkfParams{});
  ekf.reset({}, 0.0);
  core::WheelEncoders enc;
  enc.ticks_per_rev = 1320;
  for (int i = 0; i <= 100; ++i) {
    enc.stamp = 0.01 * i;
    enc.ticks = {10 * i, 10 * i};
    ekf.onEncoders(enc);
  }
  core::Imu late;
  late.stamp = 0.2;  // 0.8 s late
  late.angular_velocity = {0, 0, 0.0};
  ekf.onImu(late);
  core::Imu bad;
  bad.stamp = 1.0;
  bad.angular_velocity = {0, 0, std::nan("")};
  ekf.onImu(bad);
  core::YawAngle yaw_bad;
  yaw_bad.stamp = 1.0;
  yaw_bad.yaw = std::numeric_limits<double>::infinity();
  ekf.onYaw(yaw_bad);
  const core::Odometry e = ekf.estimate(1.0);
  EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.yaw));
  EXPECT_NEAR(e.pose.x, ticksToDistance(1000, 0.0325, 1320), 0.01);
  EXPECT_NEAR(e.pose.yaw, 0.0, 1e-6);
}

TEST(Ekf, ResetStartsOver) {
  SimOptions o;
  o.duration_s = 3.0;
  const SimRun run = testing::simulate(o, stillThen(0.2, 0.3, 0.3));
  EkfEstimator ekf(testing::nominalCar(), EkfParams{});
  ekf.reset({}, 0.0);
  testing::replayToEnd(run, ekf);
  ekf.reset({2.0, 3.0, -3.0}, 5.0);
  const core::Odometry e = ekf.estimate(5.5);
  EXPECT_DOUBLE_EQ(e.pose.x, 2.0);
  EXPECT_DOUBLE_EQ(e.pose.y, 3.0);
  EXPECT_NEAR(e.pose.yaw, -3.0, 1e-12);
  EXPECT_EQ(e.linear_x, 0.0);
}

// A drive with every sensor noisy and the JP61 on: its readings arrive 12.3 ms late, so they
// are held among newer measurements.
SimRun noisyDrive(double duration_s) {
  SimOptions o;
  o.duration_s = duration_s;
  o.gyro_noise_std = 0.0009;
  o.jp61_noise_std = 0.001;
  o.jp61_offset_rad = 0.3;
  return testing::simulate(o, [](double t) { return std::pair{t < 1.0 ? 0.0 : 0.3, t < 1.0 ? 0.0 : 0.8 * std::sin(t)}; });
}

void expectSameEstimate(const core::Odometry& a, const core::Odometry& b, double t) {
  EXPECT_EQ(a.pose.x, b.pose.x) << "t = " << t;
  EXPECT_EQ(a.pose.y, b.pose.y) << "t = " << t;
  EXPECT_EQ(a.pose.yaw, b.pose.yaw) << "t = " << t;
  EXPECT_EQ(a.linear_x, b.linear_x) << "t = " << t;
  EXPECT_EQ(a.angular_z, b.angular_z) << "t = " << t;
  EXPECT_EQ(a.pose_covariance, b.pose_covariance) << "t = " << t;
  EXPECT_EQ(a.twist_covariance, b.twist_covariance) << "t = " << t;
}

// estimate() keeps the filter with the held measurements applied between calls and applies only
// what is new: an estimator asked after every message agrees bit for bit with one asked once a
// second, whose copy is stale every time (a JP61 reading held among newer measurements, a reset).
TEST(Ekf, EstimatesDoNotDependOnWhenTheyAreAsked) {
  const SimRun run = noisyDrive(6.0);
  for (const EkfParams& params : {EkfParams{}, static_cast<EkfParams>(EkfJp61Params{})}) {
    EkfEstimator often(testing::nominalCar(), params), seldom(testing::nominalCar(), params);
    double next_check = 1.0;
    bool restarted = false;
    for (auto* e : {&often, &seldom}) e->reset({}, 0.0);
    for (const auto& d : run.deliveries) {
      if (d.time >= next_check) {
        expectSameEstimate(often.estimate(next_check), seldom.estimate(next_check), next_check);
        next_check += 1.0;
      }
      if (d.time >= 4.5 && !restarted) {
        for (auto* e : {&often, &seldom}) e->reset({0.1, 0.2, 0.3}, d.time);
        restarted = true;
      }
      estimation::deliver(often, d.msg);
      estimation::deliver(seldom, d.msg);
      often.estimate(d.time);
    }
    EXPECT_EQ(often.gyroBias(), seldom.gyroBias());
    expectSameEstimate(often.estimate(6.0), seldom.estimate(6.0), 6.0);
  }
}

// The same after a reset that follows an estimate whose copy has since caught up with the filter
// (the held readings it applied were all released): the copy must not outlive the reset.
TEST(Ekf, ResetForgetsWhatAnEstimateApplied) {
  EkfEstimator used(testing::nominalCar(), EkfParams{}), fresh(testing::nominalCar(), EkfParams{});
  used.reset({}, 0.0);
  core::Imu imu;
  imu.angular_velocity = {0.0, 0.0, 0.5};
  for (int i = 1; i <= 3; ++i) {
    imu.stamp = 0.005 * i;
    used.onImu(imu);
  }
  used.estimate(0.015);
  imu.stamp = 1.0;
  used.onImu(imu);  // releases the three, holds this one
  for (auto* e : {&used, &fresh}) e->reset({1.0, 2.0, 0.5}, 2.0);
  imu.stamp = 2.005;
  for (auto* e : {&used, &fresh}) e->onImu(imu);
  expectSameEstimate(used.estimate(2.01), fresh.estimate(2.01), 2.01);
}

// Once the histories have their length, the estimator's tick (the messages since the last one,
// then an estimate, at 100 Hz) allocates nothing: no copy of the filter, no queue block.
TEST(Ekf, SteadyStateTickAllocatesNothing) {
  const SimRun run = noisyDrive(6.0);
  for (const EkfParams& params : {EkfParams{}, static_cast<EkfParams>(EkfJp61Params{})}) {
    EkfEstimator ekf(testing::nominalCar(), params);
    ekf.reset({}, 0.0);
    std::optional<test_support::AllocationCounter> allocations;
    double next_tick = 0.01;
    for (const auto& d : run.deliveries) {
      for (; d.time >= next_tick; next_tick += 0.01) ekf.estimate(next_tick);
      if (d.time >= 3.0 && !allocations) allocations.emplace();
      estimation::deliver(ekf, d.msg);
    }
    ASSERT_TRUE(allocations);
    EXPECT_EQ(allocations->count(), 0) << params.jp61_fusion;
  }
}

}  // namespace
}  // namespace carbench::estimation

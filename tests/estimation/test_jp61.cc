#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "core/random.h"
#include "estimation/ekf.h"
#include "estimation/jp61_fusion.h"
#include "estimation/unicycle_sim.h"

namespace carbench::estimation {
namespace {

using core::degToRad;
using core::kPi;
using core::radToDeg;
using testing::SimOptions;
using testing::SimRun;

TEST(Jp61Fusion, AdaptiveWeights) {
  const Jp61Weights w;
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.0, 0.0, w), 0.1);
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.005, -0.01, w), 0.1);
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.3, 0.5, w), 0.8);
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.0, -0.31, w), 0.8);
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.3, 0.0, w), 0.5);
  EXPECT_DOUBLE_EQ(adaptiveOdomWeight(0.0, 0.2, w), 0.5);
}

TEST(Jp61Fusion, FusedYawBlendsOnTheCircle) {
  EXPECT_NEAR(fuseYaw(0.2, 0.4, 0.5), 0.3, 1e-15);
  // Either side of the seam: the blend is near pi, not near 0.
  const double f = fuseYaw(kPi - 0.1, -kPi + 0.1, 0.5);
  EXPECT_NEAR(std::abs(f), kPi, 1e-12);
  EXPECT_NEAR(core::angleDiff(fuseYaw(kPi - 0.1, -kPi + 0.1, 0.1), kPi - 0.08), 0.0, 1e-12);
  EXPECT_NEAR(fuseYaw(3.0, 1.0, 0.0), 3.0, 1e-15);
  EXPECT_NEAR(fuseYaw(3.0, 1.0, 1.0), 1.0, 1e-15);
}

TEST(Jp61Fusion, ZeroPointAveragesAcrossTheSeam) {
  Jp61ZeroPoint z;
  // The reference yaw sits at pi and wraps between samples; readings are accumulated angles.
  core::RandomStream rng(5, "zero");
  const double offset = 7.0;  // the part's zero point minus the world yaw
  for (int i = 0; i < 50; ++i) {
    const double ref = core::wrapAngle(kPi + 0.001 * rng.normal());
    z.addStill(0.02 * i, kPi + offset + 0.0001 * rng.normal(), ref);
  }
  EXPECT_FALSE(z.calibrated());
  EXPECT_NEAR(z.span(), 0.98, 1e-12);
  z.finish();
  ASSERT_TRUE(z.calibrated());
  EXPECT_NEAR(core::angleDiff(z.offset(), offset), 0.0, 0.001);
  EXPECT_NEAR(core::angleDiff(z.worldYaw(offset + 1.0), 1.0), 0.0, 0.001);
}

TEST(Jp61Fusion, YawHistoryInterpolatesOnTheCircle) {
  YawHistory h(1.0);
  EXPECT_FALSE(h.at(0.0).has_value());
  h.push(0.0, kPi - 0.05, 5.0);
  h.push(0.02, -kPi + 0.05, 5.0);
  EXPECT_NEAR(std::abs(*h.at(0.01)), kPi, 1e-12);
  EXPECT_NEAR(*h.at(0.03), -kPi + 0.10, 1e-12);  // extrapolated with omega
  EXPECT_FALSE(h.at(-0.01).has_value());
  h.shift(0.01, 0.2);
  EXPECT_NEAR(*h.at(0.0), kPi - 0.05, 1e-12);
  EXPECT_NEAR(*h.at(0.02), -kPi + 0.25, 1e-12);
  for (int i = 2; i < 200; ++i) h.push(0.02 * i, 0.0, 0.0);
  EXPECT_FALSE(h.at(1.0).has_value());  // older than 1 s
}

EkfParams ekfWith(const std::string& fusion, bool imu) {
  EkfParams p = EkfJp61Params{};
  p.jp61_fusion = fusion;
  if (!imu) p.imu0_config = SensorConfig{};
  return p;
}

// Still 1.5 s, then a 90 degree turn in place at 0.5 rad/s, then still 1 s.
testing::Profile quarterTurn(double still_s = 1.5) {
  const double turn_s = (kPi / 2.0) / 0.5;
  return [=](double t) { return std::pair{0.0, t >= still_s && t < still_s + turn_s ? 0.5 : 0.0}; };
}

double finalYawError(const SimRun& run, const EkfParams& p, const core::Pose2& start, EkfEstimator** out = nullptr) {
  static thread_local std::unique_ptr<EkfEstimator> keep;
  keep = std::make_unique<EkfEstimator>(testing::nominalCar(), p);
  keep->reset(start, 0.0);
  const core::Odometry e = testing::replayToEnd(run, *keep);
  if (out) *out = keep.get();
  const double end = run.step_s * static_cast<double>(run.truth.size() - 1);
  return std::abs(core::angleDiff(e.pose.yaw, run.truthAt(end).yaw));
}

// Odometry with a 1 cm track error over-reads the turn by 6 % (5.4 degrees); the JP61, with a
// random zero point calibrated while the car stood still, brings the yaw within 1 degree.
TEST(Jp61Fusion, CalibratedJp61FixesTheTrackError) {
  core::RandomStream rng(2024, "offsets");
  for (int trial = 0; trial < 4; ++trial) {
    SimOptions o;
    o.car.track_m = 0.175;
    o.duration_s = 5.7;
    o.start = {0.0, 0.0, rng.uniform(-kPi, kPi)};
    o.jp61_offset_rad = rng.uniform(-kPi, kPi);
    o.jp61_noise_std = 1e-4;
    o.seed = 100 + trial;
    const SimRun run = testing::simulate(o, quarterTurn());
    const double without = finalYawError(run, ekfWith("none", false), o.start);
    EkfEstimator* est = nullptr;
    const double adaptive = finalYawError(run, ekfWith("adaptive", false), o.start, &est);
    EXPECT_TRUE(est->core().jp61ZeroPoint().calibrated());
    EXPECT_GE(est->core().jp61ZeroPoint().samples(), 50);
    const double measurement = finalYawError(run, ekfWith("ekf_measurement", false), o.start);
    EXPECT_GT(without, degToRad(4.0)) << "trial " << trial;
    EXPECT_LT(adaptive, degToRad(1.0)) << "trial " << trial << ": " << radToDeg(adaptive) << " deg";
    EXPECT_LT(measurement, degToRad(1.0)) << "trial " << trial << ": " << radToDeg(measurement) << " deg";
  }
}

TEST(Jp61Fusion, ReadFailuresAndAMissingJp61AreHarmless) {
  SimOptions o;
  o.car.track_m = 0.175;
  o.duration_s = 5.7;
  o.jp61_offset_rad = 1.234;
  o.jp61_failure_prob = 0.5;
  const SimRun run = testing::simulate(o, quarterTurn());
  EXPECT_LT(finalYawError(run, ekfWith("adaptive", false), {}), degToRad(1.0));

  // No JP61 at all: ekf_jp61 is the plain ekf.
  o.jp61 = false;
  const SimRun none = testing::simulate(o, quarterTurn());
  EkfEstimator a(testing::nominalCar(), EkfJp61Params{}), b(testing::nominalCar(), EkfParams{});
  a.reset({}, 0.0);
  b.reset({}, 0.0);
  EXPECT_NEAR(testing::replayToEnd(none, a).pose.yaw, testing::replayToEnd(none, b).pose.yaw, 1e-12);
  EXPECT_FALSE(a.core().jp61ZeroPoint().calibrated());
}

TEST(Jp61Fusion, CarMovingBeforeTheCalibrationEndsStillWorks) {
  SimOptions o;
  o.car.track_m = 0.175;
  o.duration_s = 4.5;
  o.jp61_offset_rad = -2.0;
  for (double still_s : {0.3, 0.0}) {
    const SimRun run = testing::simulate(o, quarterTurn(still_s));
    EkfEstimator* est = nullptr;
    EXPECT_LT(finalYawError(run, ekfWith("adaptive", false), {}, &est), degToRad(1.0)) << still_s;
    EXPECT_TRUE(est->core().jp61ZeroPoint().calibrated());
  }
}

// Circling several times through +-pi (with a zero point near -pi): the estimated yaw moves
// smoothly modulo 2 pi, never jumps, and stays within 1 degree of the truth.
TEST(Jp61Fusion, CirclingThroughPiHasNoJump) {
  SimOptions o;
  o.car.track_m = 0.172;
  o.start = {0.0, 0.0, 3.0};
  o.duration_s = 40.0;
  o.jp61_offset_rad = -3.1;
  o.jp61_noise_std = 1e-4;
  o.gyro_noise_std = 0.0009;
  o.gyro_bias = 3.4e-5;
  const double omega = 0.8;
  const SimRun run = testing::simulate(o, [&](double t) { return t < 1.2 ? std::pair{0.0, 0.0} : std::pair{0.3, omega}; });
  ASSERT_GT(run.unwrappedYawAt(o.duration_s) - o.start.yaw, 4.0 * 2.0 * kPi);
  for (const std::string fusion : {"adaptive", "ekf_measurement"}) {
    EkfEstimator est(testing::nominalCar(), ekfWith(fusion, true));
    est.reset(o.start, 0.0);
    double last_yaw = o.start.yaw, max_step = 0.0, max_err = 0.0;
    testing::replay(run, est, 50.0, [&](double now, const core::Odometry& e) {
      const double step = std::abs(core::angleDiff(e.pose.yaw, last_yaw));
      max_step = std::max(max_step, step);
      last_yaw = e.pose.yaw;
      EXPECT_GE(e.pose.yaw, -kPi);
      EXPECT_LT(e.pose.yaw, kPi);
      max_err = std::max(max_err, std::abs(core::angleDiff(e.pose.yaw, run.truthAt(now).yaw)));
    });
    EXPECT_LT(max_step, omega * 0.02 + 0.005) << fusion;
    EXPECT_LT(max_err, degToRad(1.0)) << fusion << ": " << radToDeg(max_err) << " deg";
  }
}

// Turning at 1 rad/s, a JP61 reading delivered 12.3 ms late (and lagging its stamp by the
// 25 Hz low-pass) compared with the newest estimate drags the yaw back by ~0.7 degrees or
// more; compared with the estimate at its stamp it does not bias the yaw.
TEST(Jp61Fusion, LatencyCompensationRemovesTheLagBias) {
  SimOptions o;
  o.duration_s = 12.0;
  o.jp61_offset_rad = 0.5;
  o.jp61_noise_std = 1e-4;
  o.gyro_noise_std = 0.0009;
  const SimRun run = testing::simulate(o, [](double t) { return t < 1.5 ? std::pair{0.0, 0.0} : std::pair{0.2, 1.0}; });
  auto meanError = [&](EkfParams p) {
    EkfEstimator est(testing::nominalCar(), p);
    est.reset({}, 0.0);
    double sum = 0.0;
    int n = 0;
    testing::replay(run, est, 50.0, [&](double now, const core::Odometry& e) {
      if (now < 4.0) return;  // the turn's transient
      sum += core::angleDiff(e.pose.yaw, run.truthAt(now).yaw);
      ++n;
    });
    return sum / n;
  };
  EkfParams compensated = EkfJp61Params{};
  EkfParams naive = compensated;
  naive.jp61_latency_compensation = false;
  EkfParams no_group_delay = compensated;
  no_group_delay.jp61_group_delay_s = 0.0;
  EkfParams no_window = compensated;
  no_window.reorder_window_s = 0.0;  // every JP61 reading is late: the yaw history handles it
  const double e_comp = meanError(compensated), e_naive = meanError(naive);
  const double e_no_gd = meanError(no_group_delay), e_no_window = meanError(no_window);
  EXPECT_LT(std::abs(e_comp), degToRad(0.1)) << radToDeg(e_comp) << " deg";
  EXPECT_LT(std::abs(e_no_window), degToRad(0.1)) << radToDeg(e_no_window) << " deg";
  EXPECT_LT(e_naive, -degToRad(0.6)) << radToDeg(e_naive) << " deg";
  EXPECT_LT(e_no_gd, -degToRad(0.2)) << radToDeg(e_no_gd) << " deg";
  EXPECT_GT(e_no_gd, -degToRad(0.5)) << radToDeg(e_no_gd) << " deg";
}

}  // namespace
}  // namespace carbench::estimation

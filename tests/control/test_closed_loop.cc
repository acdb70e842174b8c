// Closed loop without a simulator: every controller drives a kinematic unicycle (dt = 20 ms,
// optionally behind a pure 80 ms command delay) along hand-made paths.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>

#include "control/controller.h"
#include "control/pid.h"
#include "control/pure_pursuit.h"
#include "paths.h"
#include "support/allocation_counter.h"

namespace carbench::control {
namespace {

using core::Json;
using testing::circlePath;
using testing::simulate;
using testing::sinePath;
using testing::straightPath;

struct Case {
  std::string type;
  int delay_ticks;  // 0, or 4 = 80 ms at 50 Hz (delay compensation on, delay_s = 0.08)
};

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.type + (info.param.delay_ticks > 0 ? "_delayed" : "_ideal");
}

std::unique_ptr<Controller> make(const Case& c) {
  Json j = {{"type", c.type}, {"delay_compensation", c.delay_ticks > 0}};
  return makeController(&j, "test");
}

class ClosedLoop : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedLoop, ConvergesToStraightLineFromLateralOffset) {
  auto c = make(GetParam());
  const core::Path path = straightPath(8.0, 0.4);
  const auto run = simulate(*c, path, {0.0, 0.2, 0.0}, 12.0, GetParam().delay_ticks);
  EXPECT_NEAR(run.lateral.front(), 0.2, 1e-9);
  EXPECT_LT(run.maxAbsLateralAfter(5.0), 0.02) << GetParam().type;
  // Converges without a large overshoot to the other side.
  double most_negative = 0.0;
  for (const double l : run.lateral) most_negative = std::min(most_negative, l);
  EXPECT_GT(most_negative, -0.1) << GetParam().type;
  EXPECT_FALSE(c->finished());
  // The controller's own view agrees with the truth here (it sees the true pose).
  EXPECT_NEAR(c->debug().lateral_error, run.lateral.back(), 1e-3);
  ASSERT_TRUE(c->debug().lookahead.has_value());
  EXPECT_EQ(c->debug().predicted.has_value(), GetParam().delay_ticks > 0);
}

TEST_P(ClosedLoop, TracksUnitCircleWithSmallSteadyError) {
  auto c = make(GetParam());
  const core::Path path = circlePath(1.0, 1.5 * 2.0 * core::kPi, 0.4);
  const auto run = simulate(*c, path, {0.0, 0.0, 0.0}, 20.0, GetParam().delay_ticks);
  EXPECT_LT(run.maxAbsLateralAfter(5.0), 0.02) << GetParam().type;
  EXPECT_LT(run.rmsLateralAfter(5.0), 0.01) << GetParam().type;
}

TEST_P(ClosedLoop, RespectsLimitsEveryTick) {
  auto c = make(GetParam());
  const core::Path path = sinePath(8.0, 0.4, 2.0, 0.6);
  const auto run = simulate(*c, path, {0.0, -0.3, 0.5}, 15.0, GetParam().delay_ticks);
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    EXPECT_LE(std::abs(run.v_cmd[i]), 0.7 + 1e-12);
    EXPECT_LE(std::abs(run.omega_cmd[i]), 3.0 + 1e-12);
    if (i > 0 && run.v_cmd[i] != 0.0) {
      EXPECT_LE(std::abs(run.v_cmd[i] - run.v_cmd[i - 1]), 1.0 * 0.02 + 1e-12) << run.t[i];
      EXPECT_LE(std::abs(run.omega_cmd[i] - run.omega_cmd[i - 1]), 6.0 * 0.02 + 1e-12) << run.t[i];
    }
  }
}

// After its first seconds a controller's tick allocates nothing: the delayed cases predict from
// their own recent commands (predict_with = "history"; the MPC always keeps them).
TEST_P(ClosedLoop, SteadyStateTickAllocatesNothing) {
  Json j = {{"type", GetParam().type}, {"delay_compensation", GetParam().delay_ticks > 0}, {"predict_with", "history"}};
  auto c = makeController(&j, "test");
  c->setPath(sinePath(20.0, 0.4, 2.0, 0.5));
  ControllerInput in;
  in.pose = {0.0, 0.1, 0.0};
  std::optional<test_support::AllocationCounter> allocations;
  for (int k = 0; k < 1000; ++k) {
    if (k == 250) allocations.emplace();
    in.stamp = 0.02 * k;
    const core::Twist cmd = c->compute(in, 0.02);
    in.pose = predictPose(in.pose, cmd.linear_x, cmd.angular_z, 0.02);
    in.v = in.last_cmd_v = cmd.linear_x;
    in.omega = in.last_cmd_omega = cmd.angular_z;
  }
  EXPECT_FALSE(c->finished());
  ASSERT_TRUE(allocations);
  EXPECT_EQ(allocations->count(), 0) << GetParam().type;
}

INSTANTIATE_TEST_SUITE_P(Controllers, ClosedLoop,
                         ::testing::Values(Case{"pure_pursuit", 0}, Case{"stanley", 0}, Case{"pid", 0},
                                           Case{"sliding_mode", 0}, Case{"pure_pursuit", 4}, Case{"stanley", 4},
                                           Case{"pid", 4}, Case{"sliding_mode", 4}, Case{"regulated_pure_pursuit", 0},
                                           Case{"regulated_pure_pursuit", 4}, Case{"mpc", 0}, Case{"mpc", 4}),
                         caseName);

// Lateral RMS (after 2 s) of a controller on a delayed unicycle following a curved path.
double lateralRms(Json config, const core::Path& path, double offset, int delay_ticks) {
  auto c = makeController(&config, "test");
  const auto run = simulate(*c, path, {0.0, offset, path.points.front().yaw}, 25.0, delay_ticks);
  return run.rmsLateralAfter(2.0);
}

TEST(DelayCompensation, StopsPurePursuitSnakingBehindDelay) {
  // A short lookahead (0.15 m, the field curve's low-speed value, here at 0.6 m/s) is where an
  // 80 ms delay makes pure pursuit snake. (With the default curve's 0.36 m at 0.6 m/s the
  // delay is harmless on smooth curves: it even offsets pure pursuit's corner cutting.)
  const core::Path path = sinePath(12.0, 0.3, 3.0, 0.6);
  Json pp = {{"type", "pure_pursuit"}, {"lookahead", {{"mode", "table"}, {"table", {{0.0, 0.15}}}}}};
  Json on = pp, off = pp;
  on["delay_compensation"] = true;
  off["delay_compensation"] = false;
  const double rms_on = lateralRms(on, path, 0.1, 4);
  const double rms_off = lateralRms(off, path, 0.1, 4);
  const double rms_ideal = lateralRms(off, path, 0.1, 0);
  RecordProperty("rms_compensated_mm", std::to_string(rms_on * 1000));
  RecordProperty("rms_uncompensated_mm", std::to_string(rms_off * 1000));
  EXPECT_LT(rms_on, 0.5 * rms_off) << "compensated " << rms_on << " m, uncompensated " << rms_off << " m";
  EXPECT_LT(rms_on, rms_ideal + 0.005) << "compensated " << rms_on << " m, no delay " << rms_ideal << " m";

  // The same on a unit circle at 0.5 m/s.
  const core::Path circle = circlePath(1.0, 6.0, 0.5);
  EXPECT_LT(lateralRms(on, circle, 0.1, 4), 0.5 * lateralRms(off, circle, 0.1, 4));
}

TEST(DelayCompensation, DefaultPurePursuitStaysCloseToTheUndelayedLoop) {
  const core::Path path = sinePath(10.0, 0.4, 2.5, 0.5);
  const double ideal = lateralRms({{"type", "pure_pursuit"}, {"delay_compensation", false}}, path, 0.0, 0);
  const double on = lateralRms({{"type", "pure_pursuit"}}, path, 0.0, 4);
  EXPECT_NEAR(on, ideal, 0.15 * ideal);
}

TEST(DelayCompensation, HelpsTheOtherControllersToo) {
  const core::Path path = sinePath(10.0, 0.4, 2.5, 0.5);
  for (const char* type : {"stanley", "pid", "sliding_mode"}) {
    const double on = lateralRms({{"type", type}, {"delay_compensation", true}}, path, 0.0, 4);
    const double off = lateralRms({{"type", type}, {"delay_compensation", false}}, path, 0.0, 4);
    EXPECT_LT(on, 0.5 * off) << type << ": compensated " << on << " m, uncompensated " << off << " m";
  }
}

TEST(DelayCompensation, HistoryPredictionIsExactForAPureDelay) {
  // With predict_with = "history" (a textbook Smith predictor) the delayed loop is the
  // undelayed loop shifted by the delay, tick for tick.
  const core::Path path = sinePath(10.0, 0.4, 2.5, 0.5);
  for (const auto& type : controllerTypes()) {
    // The MPC predicts with its own motor-lag model, not with predict_with; regulated pure
    // pursuit sets its lookahead from the measured speed, which lags the commands by the delay.
    if (type == "mpc" || type == "regulated_pure_pursuit") continue;
    Json ideal_cfg = {{"type", type}, {"delay_compensation", false}};
    Json hist_cfg = {{"type", type}, {"delay_compensation", true}, {"predict_with", "history"}};
    auto ideal_c = makeController(&ideal_cfg, "test");
    auto hist_c = makeController(&hist_cfg, "test");
    const auto ideal = simulate(*ideal_c, path, {0.0, 0.1, path.points.front().yaw}, 20.0, 0);
    const auto hist = simulate(*hist_c, path, {0.0, 0.1, path.points.front().yaw}, 20.0, 4);
    double worst = 0.0;
    for (std::size_t k = 0; k + 4 < hist.lateral.size(); ++k) worst = std::max(worst, std::abs(hist.lateral[k + 4] - ideal.lateral[k]));
    EXPECT_LT(worst, 1e-9) << type;
  }
}

TEST(DelayCompensation, PredictedPoseLeadsTheEstimate) {
  PurePursuit pp;  // delay compensation on by default, 0.08 s
  pp.setPath(straightPath(5.0, 0.4));
  ControllerInput in;
  in.pose = {1.0, 0.0, 0.0};
  in.v = 0.4;
  in.omega = 1.0;
  in.last_cmd_v = 0.4;
  in.last_cmd_omega = 1.0;
  pp.compute(in, 0.02);
  ASSERT_TRUE(pp.debug().predicted.has_value());
  const core::Pose2 expected = predictPose(in.pose, 0.4, 1.0, 0.08);  // filter seeded with the first sample
  EXPECT_NEAR(pp.debug().predicted->x, expected.x, 1e-12);
  EXPECT_NEAR(pp.debug().predicted->y, expected.y, 1e-12);
  EXPECT_NEAR(pp.debug().predicted->yaw, expected.yaw, 1e-12);
  // The lookahead point lies L(v_ref = 0.4) = 0.3 m along the path from the predicted projection.
  ASSERT_TRUE(pp.debug().lookahead.has_value());
  EXPECT_NEAR(pp.debug().lookahead->x, expected.x + 0.3, 1e-9);
  EXPECT_NEAR(pp.debug().lookahead->y, 0.0, 1e-12);
}

TEST(Pid, IntegralRemovesYawRateBias) {
  // A 0.1 rad/s yaw-rate bias (about a 1.5 mm wheel-radius error at 0.4 m/s) leaves a steady
  // offset under P + yaw control; the integral removes it.
  const core::Path path = straightPath(8.0, 0.4);
  Json with_i = {{"type", "pid"}};
  Json without_i = {{"type", "pid"}, {"ki", 0.0}};
  auto a = makeController(&with_i, "test");
  auto b = makeController(&without_i, "test");
  const auto run_i = simulate(*a, path, {0.0, 0.0, 0.0}, 14.0, 0, 0.02, 0.1);
  const auto run_p = simulate(*b, path, {0.0, 0.0, 0.0}, 14.0, 0, 0.02, 0.1);
  EXPECT_GT(run_p.maxAbsLateralAfter(8.0), 0.02);
  EXPECT_LT(run_i.maxAbsLateralAfter(8.0), 0.005);
  EXPECT_LT(run_i.maxAbsLateralAfter(0.0), 0.05);
}

TEST(Pid, IntegralStaysClampedAndSeparated) {
  Pid pid;
  pid.setPath(straightPath(20.0, 0.4));
  ControllerInput in;
  in.pose = {1.0, 0.03, 0.0};  // inside the integral zone (0.05 m): integrates
  in.last_cmd_v = 0.4;
  for (int k = 0; k < 2000; ++k) pid.compute(in, 0.02);
  EXPECT_NEAR(pid.integral() * pid.params().ki, -pid.params().integral_max_radps, 1e-12);
  pid.reset();
  in.pose = {1.0, 0.2, 0.0};  // outside the zone: does not integrate
  for (int k = 0; k < 100; ++k) pid.compute(in, 0.02);
  EXPECT_EQ(pid.integral(), 0.0);
}

int signFlips(const std::vector<double>& x, std::size_t from) {
  int flips = 0;
  for (std::size_t i = from + 1; i < x.size(); ++i) flips += (x[i] > 0.0) != (x[i - 1] > 0.0) ? 1 : 0;
  return flips;
}

TEST(SlidingMode, BoundaryLayerPreventsChattering) {
  const core::Path path = straightPath(8.0, 0.4);
  Json layer = {{"type", "sliding_mode"}};
  Json sign = {{"type", "sliding_mode"}, {"boundary_layer", 0.0}};
  auto a = makeController(&layer, "test");
  auto b = makeController(&sign, "test");
  const auto smooth = simulate(*a, path, {0.0, 0.2, 0.0}, 12.0, 0);
  const auto chatter = simulate(*b, path, {0.0, 0.2, 0.0}, 12.0, 0);
  const std::size_t from = 300;  // after 6 s
  EXPECT_LE(signFlips(smooth.omega_cmd, from), 2);
  EXPECT_GT(signFlips(chatter.omega_cmd, from), 20);
  // Both converge; the layer costs no accuracy worth mentioning.
  EXPECT_LT(smooth.maxAbsLateralAfter(5.0), 0.005);
  EXPECT_LT(chatter.maxAbsLateralAfter(5.0), 0.005);
}

}  // namespace
}  // namespace carbench::control

// Regulated pure pursuit's pure functions and controller, and the curvature feed-forward of pure
// pursuit and Stanley.
#include <gtest/gtest.h>

#include <cmath>

#include "control/controller.h"
#include "control/control_laws.h"
#include "control/pure_pursuit.h"
#include "control/regulated_pure_pursuit.h"
#include "control/stanley.h"
#include "paths.h"

namespace carbench::control {
namespace {

using core::Json;
using testing::circlePath;
using testing::simulate;
using testing::sinePath;
using testing::straightPath;

TEST(RegulationFunctions, CurvatureRegulatedSpeed) {
  // Radius 0.45 m with a 0.9 m threshold: half speed.
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(0.6, 1.0 / 0.45, 0.9, 0.1), 0.3);
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(-0.6, -1.0 / 0.45, 0.9, 0.1), -0.3);
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(0.6, 0.5, 0.9, 0.1), 0.6);   // radius 2 m: untouched
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(0.6, 100.0, 0.9, 0.25), 0.25);  // floored
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(0.2, 100.0, 0.9, 0.25), 0.2);   // never raised
  EXPECT_DOUBLE_EQ(curvatureRegulatedSpeed(0.6, 0.0, 0.9, 0.25), 0.6);
}

TEST(RegulationFunctions, ApproachScaledSpeed) {
  EXPECT_DOUBLE_EQ(approachScaledSpeed(0.4, 0.3, 0.6, 0.05), 0.2);
  EXPECT_DOUBLE_EQ(approachScaledSpeed(0.4, 1.0, 0.6, 0.05), 0.4);
  EXPECT_DOUBLE_EQ(approachScaledSpeed(0.4, 0.0, 0.6, 0.05), 0.05);
  EXPECT_DOUBLE_EQ(approachScaledSpeed(0.4, 0.0, 0.0, 0.05), 0.4);  // disabled
}

TEST(RegulationFunctions, TimeScaledLookaheadAndCircleExit) {
  EXPECT_DOUBLE_EQ(timeScaledLookahead(0.4, 1.5, 0.3, 0.9), 0.6);
  EXPECT_DOUBLE_EQ(timeScaledLookahead(0.1, 1.5, 0.3, 0.9), 0.3);
  EXPECT_DOUBLE_EQ(timeScaledLookahead(-1.0, 1.5, 0.3, 0.9), 0.9);
  // Segment from (0, 0.1) to (1, 0.1), circle of radius 0.5: leaves at x = sqrt(0.24).
  const core::Pose2 g = circleSegmentExit({0.0, 0.1, 0.0}, {1.0, 0.1, 0.0}, 0.5);
  EXPECT_NEAR(g.x, std::sqrt(0.24), 1e-12);
  EXPECT_NEAR(g.y, 0.1, 1e-12);
  EXPECT_NEAR(std::hypot(g.x, g.y), 0.5, 1e-12);
}

TEST(RegulatedPurePursuit, GoalIsOnTheCircleAndSpeedIsRegulated) {
  RegulatedPurePursuitParams p;
  p.tracking.delay_compensation = false;
  p.tracking.limits.max_linear_accel = 0.0;  // one tick shows the regulation, not the ramp
  p.tracking.limits.max_angular_accel = 0.0;
  p.regulated_min_speed_mps = 0.1;
  RegulatedPurePursuit rpp(p);
  // A tight circle (radius 0.4 m < 0.9 m): the regulated speed drops below the reference.
  rpp.setPath(circlePath(0.4, 5.0, 0.5));
  ControllerInput in;
  in.pose = {0.0, 0.0, 0.0};
  in.v = 0.5;
  in.last_cmd_v = 0.5;
  const core::Twist cmd = rpp.compute(in, 0.02);
  ASSERT_TRUE(rpp.debug().lookahead.has_value());
  EXPECT_NEAR(std::hypot(rpp.debug().lookahead->x, rpp.debug().lookahead->y), rpp.lastLookahead(), 1e-9);
  EXPECT_NEAR(rpp.lastLookahead(), 0.5 * 0.75, 1e-12);
  // The pure-pursuit arc's radius (about the path's 0.4 m) over 0.9 m, of 0.5 m/s.
  EXPECT_NEAR(cmd.linear_x, 0.5 / std::abs(rpp.lastCurvature()) / 0.9, 1e-12);
  EXPECT_LT(cmd.linear_x, 0.25);
  EXPECT_NEAR(cmd.angular_z, cmd.linear_x * rpp.lastCurvature(), 1e-12);
}

TEST(RegulatedPurePursuit, SlowsOnApproach) {
  RegulatedPurePursuitParams p;
  p.tracking.limits.max_linear_accel = 0.0;
  RegulatedPurePursuit rpp(p);
  rpp.setPath(straightPath(2.0, 0.4));
  ControllerInput in;
  in.pose = {1.7, 0.0, 0.0};  // 0.3 m to go, half the 0.6 m approach distance
  in.v = 0.4;
  in.last_cmd_v = 0.4;
  EXPECT_LT(rpp.compute(in, 0.02).linear_x, 0.2 + 1e-9);
}

// Lateral RMS after 2 s on a delayed unicycle.
double rms(const Json& config, const core::Path& path, int delay_ticks) {
  auto c = makeController(&config, "test");
  return simulate(*c, path, {0.0, 0.0, path.points.front().yaw}, 25.0, delay_ticks).rmsLateralAfter(2.0);
}

TEST(CurvatureFeedForward, RemovesPurePursuitCornerCutting) {
  // Pure pursuit cuts the inside of a curve by about L^2 kappa / 2; the feed-forward removes it.
  const core::Path path = circlePath(1.0, 5.0, 0.4);
  const Json plain = {{"type", "pure_pursuit"}, {"delay_compensation", false}};
  Json ff = plain;
  ff["curvature_feedforward"] = true;
  const double r_plain = rms(plain, sinePath(10.0, 0.2, 2.0, 0.4), 0);
  const double r_ff = rms(ff, sinePath(10.0, 0.2, 2.0, 0.4), 0);
  EXPECT_LT(r_ff, 0.5 * r_plain) << "plain " << r_plain << " m, feed-forward " << r_ff << " m";
  EXPECT_LT(rms(ff, path, 0), 0.002);
  // Off by default: the default pure pursuit is unchanged.
  EXPECT_FALSE(PurePursuitParams{}.curvature_feedforward);
}

TEST(CurvatureFeedForward, StanleyPreviewCoversTheDelay) {
  // Without delay compensation, reading the curvature ahead by the delay helps on a sine.
  const core::Path path = sinePath(10.0, 0.2, 2.0, 0.4);
  const Json now = {{"type", "stanley"}};
  Json ahead = now;
  ahead["curvature_preview_s"] = 0.08;
  EXPECT_LT(rms(ahead, path, 4), rms(now, path, 4));
  EXPECT_DOUBLE_EQ(StanleyParams{}.curvature_preview_s, 0.0);  // default unchanged
}

}  // namespace
}  // namespace carbench::control

// The pure control laws, checked against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/control_laws.h"
#include "core/angles.h"

namespace carbench::control {
namespace {

using core::kPi;

TEST(Lookahead, FieldDefaultCurveValues) {
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(0.1), 0.15);
  EXPECT_NEAR(fieldDefaultLookahead(0.3), 0.25, 1e-12);
  EXPECT_NEAR(fieldDefaultLookahead(0.5), 0.33, 1e-12);
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(0.7), 0.36);
  // Speed magnitude: reversing gives the same distance.
  EXPECT_NEAR(fieldDefaultLookahead(-0.3), 0.25, 1e-12);
}

TEST(Lookahead, FieldDefaultKeepsItsJumpAtPointTwo) {
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(0.0), 0.15);
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(0.1999999), 0.15);
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(0.2), 0.2);
  // Continuous at 0.4 and 0.6 m/s.
  EXPECT_NEAR(fieldDefaultLookahead(0.4), 0.3, 1e-12);
  EXPECT_NEAR(fieldDefaultLookahead(0.4 + 1e-9), 0.3, 1e-8);
  EXPECT_NEAR(fieldDefaultLookahead(0.6), 0.36, 1e-12);
  EXPECT_NEAR(fieldDefaultLookahead(0.6 + 1e-9), 0.36, 1e-12);
  EXPECT_DOUBLE_EQ(fieldDefaultLookahead(5.0), 0.36);
}

TEST(Lookahead, TableInterpolatesAndHoldsEnds) {
  const std::vector<LookaheadBreakpoint> t = {{0.1, 0.15}, {0.3, 0.25}, {0.6, 0.40}};
  EXPECT_DOUBLE_EQ(tableLookahead(t, 0.0), 0.15);
  EXPECT_DOUBLE_EQ(tableLookahead(t, 0.1), 0.15);
  EXPECT_NEAR(tableLookahead(t, 0.2), 0.20, 1e-12);
  EXPECT_NEAR(tableLookahead(t, 0.45), 0.325, 1e-12);
  EXPECT_DOUBLE_EQ(tableLookahead(t, 0.6), 0.40);
  EXPECT_DOUBLE_EQ(tableLookahead(t, 2.0), 0.40);
  const std::vector<LookaheadBreakpoint> one = {{0.3, 0.2}};
  EXPECT_DOUBLE_EQ(tableLookahead(one, 0.0), 0.2);
  EXPECT_DOUBLE_EQ(tableLookahead(one, 1.0), 0.2);
  EXPECT_DOUBLE_EQ(tableLookahead({}, 1.0), 0.0);
}

TEST(Lookahead, PolynomialAndGain) {
  const std::vector<double> c = {0.1, 0.5, 0.25};  // 0.1 + 0.5 v + 0.25 v^2
  EXPECT_NEAR(polynomialLookahead(c, 0.4), 0.1 + 0.2 + 0.04, 1e-12);
  EXPECT_NEAR(polynomialLookahead(c, -0.4), 0.34, 1e-12);
  EXPECT_DOUBLE_EQ(polynomialLookahead({}, 0.4), 0.0);
  EXPECT_NEAR(gainLookahead(0.5, 0.4, 0.15, 1.0), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(gainLookahead(0.5, 0.1, 0.15, 1.0), 0.15);
  EXPECT_DOUBLE_EQ(gainLookahead(0.5, 4.0, 0.15, 1.0), 1.0);
}

TEST(Lookahead, CurveClampsEveryMode) {
  LookaheadCurve c;
  c.min_m = 0.1;
  c.max_m = 1.0;
  EXPECT_NEAR(lookaheadDistance(c, 0.5), 0.33, 1e-12);  // field default is inside the clamp
  c.min_m = 0.3;
  EXPECT_DOUBLE_EQ(lookaheadDistance(c, 0.1), 0.3);
  c.mode = LookaheadCurve::Mode::kPolynomial;
  c.polynomial = {-1.0};
  EXPECT_DOUBLE_EQ(lookaheadDistance(c, 0.5), 0.3);  // a negative polynomial is clamped
  c.mode = LookaheadCurve::Mode::kGain;
  c.gain_s = 1.5;
  EXPECT_NEAR(lookaheadDistance(c, 0.4), 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(lookaheadDistance(c, 2.0), 1.0);
  c.mode = LookaheadCurve::Mode::kTable;
  c.table = {{0.0, 0.35}, {1.0, 0.55}};
  EXPECT_NEAR(lookaheadDistance(c, 0.5), 0.45, 1e-12);
}

TEST(PurePursuit, CurvatureStraightAheadIsZero) {
  EXPECT_DOUBLE_EQ(purePursuitCurvature(0.3, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(purePursuitCurvature(2.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(purePursuitCurvature(0.0, 0.0), 0.0);  // degenerate goal
}

TEST(PurePursuit, CurvatureOfGoalAtAngle) {
  for (const double l : {0.15, 0.3, 0.8}) {
    for (const double a : {-1.2, -0.5, 0.1, 0.4, 1.0, 2.5}) {
      const double k = purePursuitCurvature(l * std::cos(a), l * std::sin(a));
      EXPECT_NEAR(k, 2.0 * std::sin(a) / l, 1e-12) << "L " << l << " a " << a;
    }
  }
  // A goal to the left turns left (positive), to the right turns right.
  EXPECT_GT(purePursuitCurvature(0.3, 0.05), 0.0);
  EXPECT_LT(purePursuitCurvature(0.3, -0.05), 0.0);
  // The arc really passes through the goal: the circle of radius 1/k centred at (0, 1/k).
  const double gx = 0.25, gy = 0.1;
  const double r = 1.0 / purePursuitCurvature(gx, gy);
  EXPECT_NEAR(std::hypot(gx, gy - r), r, 1e-12);
}

TEST(Prediction, ArcAtConstantSpeedAndYawRate) {
  const double v = 0.4, w = 1.0, t = 0.08;
  const core::Pose2 p = predictPose({0.0, 0.0, 0.0}, v, w, t);
  const double r = v / w;
  EXPECT_NEAR(p.x, r * std::sin(w * t), 1e-12);
  EXPECT_NEAR(p.y, r * (1.0 - std::cos(w * t)), 1e-12);
  EXPECT_NEAR(p.yaw, w * t, 1e-12);
  // By hand: x = 0.4 sin 0.08 = 0.031966 m, y = 0.4 (1 - cos 0.08) = 0.001279 m.
  EXPECT_NEAR(p.x, 0.0319659, 1e-6);
  EXPECT_NEAR(p.y, 0.0012793, 1e-6);
}

TEST(Prediction, ArcFromAnArbitraryPoseMatchesFineIntegration) {
  const core::Pose2 start{1.0, -2.0, 2.8};
  const double v = 0.4, w = 1.0, t = 0.08;
  core::Pose2 q = start;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double h = t / n;
    q.x += v * std::cos(q.yaw + 0.5 * w * h) * h;  // midpoint rule
    q.y += v * std::sin(q.yaw + 0.5 * w * h) * h;
    q.yaw += w * h;
  }
  const core::Pose2 p = predictPose(start, v, w, t);
  EXPECT_NEAR(p.x, q.x, 1e-9);
  EXPECT_NEAR(p.y, q.y, 1e-9);
  EXPECT_NEAR(core::angleDiff(p.yaw, q.yaw), 0.0, 1e-9);
  // The arc is not the straight line: the straight-line prediction is off by about v t^2 w / 2.
  const double straight_y = start.y + v * t * std::sin(start.yaw);
  const double straight_x = start.x + v * t * std::cos(start.yaw);
  EXPECT_GT(std::hypot(p.x - straight_x, p.y - straight_y), 0.001);
}

TEST(Prediction, StraightLimitAndBackwards) {
  const core::Pose2 p = predictPose({0.0, 0.0, kPi / 2}, 0.5, 0.0, 0.1);
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, 0.05, 1e-12);
  // Tiny omega is continuous with the arc formula.
  const core::Pose2 a = predictPose({0.0, 0.0, 0.3}, 0.5, 1e-10, 0.1);
  const core::Pose2 b = predictPose({0.0, 0.0, 0.3}, 0.5, 1e-6, 0.1);
  EXPECT_NEAR(a.x, b.x, 1e-7);
  EXPECT_NEAR(a.y, b.y, 1e-7);
  // Forward then backward returns to the start.
  const core::Pose2 f = predictPose({0.2, 0.1, 0.5}, 0.4, 1.3, 0.2);
  const core::Pose2 back = predictPose(f, 0.4, 1.3, -0.2);
  EXPECT_NEAR(back.x, 0.2, 1e-12);
  EXPECT_NEAR(back.y, 0.1, 1e-12);
  EXPECT_NEAR(back.yaw, 0.5, 1e-12);
}

TEST(LowPass, StepResponseAtTimeConstant) {
  const double fc = 10.0;
  const double tau = 1.0 / (2.0 * kPi * fc);
  for (const int n : {1, 10, 37}) {
    const double dt = tau / n;
    double y = 0.0;
    for (int i = 0; i < n; ++i) y = lowPassStep(y, 1.0, dt, fc);
    EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 1e-12) << n << " steps";
  }
  // At a 50 Hz control rate (dt = 20 ms > tau) the step is still exact at the samples.
  double y = 0.0;
  y = lowPassStep(y, 1.0, 0.02, fc);
  EXPECT_NEAR(y, 1.0 - std::exp(-0.02 / tau), 1e-12);
}

TEST(LowPass, AlphaEdgesAndFilterState) {
  EXPECT_DOUBLE_EQ(lowPassAlpha(0.02, 0.0), 1.0);  // no filtering
  EXPECT_DOUBLE_EQ(lowPassAlpha(0.0, 10.0), 0.0);
  LowPassFilter seeded(10.0);
  EXPECT_DOUBLE_EQ(seeded.update(2.0, 0.02), 2.0);  // the first sample seeds
  LowPassFilter zero(10.0, false);
  const double tau = 1.0 / (2.0 * kPi * 10.0);
  EXPECT_NEAR(zero.update(1.0, tau), 1.0 - std::exp(-1.0), 1e-12);
  zero.reset();
  EXPECT_DOUBLE_EQ(zero.value(), 0.0);
}

TEST(Stanley, AngleAndOmega) {
  const StanleyGains g{2.0, 0.1, 3.0};
  EXPECT_DOUBLE_EQ(stanleyAngle(0.0, 0.0, 0.4, g), 0.0);
  EXPECT_NEAR(stanleyAngle(0.1, 0.2, 0.4, g), 0.1 + std::atan2(0.4, 0.5), 1e-12);
  // Path to the left (e > 0): turn left; to the right: turn right.
  EXPECT_GT(stanleyOmega(0.0, 0.1, 0.4, 0.4, 0.0, g), 0.0);
  EXPECT_LT(stanleyOmega(0.0, -0.1, 0.4, 0.4, 0.0, g), 0.0);
  // On the path, only the curvature feed-forward remains.
  EXPECT_DOUBLE_EQ(stanleyOmega(0.0, 0.0, 0.4, 0.4, 1.0, g), 0.4);
  // Bounded at standstill by the softening: |angle| < pi / 2 + |heading error|.
  EXPECT_LT(std::abs(stanleyAngle(0.0, 10.0, 0.0, g)), kPi / 2);
}

TEST(Pid, LawTerms) {
  const PidGains g{4.0, 0.5, 0.2, 2.0};
  EXPECT_DOUBLE_EQ(pidOmega(0.0, 0.0, 0.0, 0.0, 0.4, 1.0, g), 0.4);
  EXPECT_NEAR(pidOmega(0.1, 0.2, -0.05, 0.03, 0.4, 0.5, g), 0.2 + 0.4 + 0.1 - 0.01 + 0.06, 1e-12);
}

TEST(SlidingMode, SurfaceAndLaw) {
  SlidingModeGains g;
  EXPECT_DOUBLE_EQ(slidingSurface(0.0, 0.0, g.lambda), 0.0);
  EXPECT_NEAR(slidingSurface(0.1, 0.2, 3.0), std::sin(0.2) + 0.3, 1e-12);
  // On the path, only the feed-forward.
  EXPECT_DOUBLE_EQ(slidingModeOmega(0.0, 0.0, 0.4, 1.0, g), 0.4);
  // Turns towards the path, and not at all at standstill.
  EXPECT_GT(slidingModeOmega(0.1, 0.0, 0.4, 0.0, g), 0.0);
  EXPECT_LT(slidingModeOmega(-0.1, 0.0, 0.4, 0.0, g), 0.0);
  EXPECT_DOUBLE_EQ(slidingModeOmega(0.2, 0.3, 0.0, 1.0, g), 0.0);
  // The reaching law holds: ds/dt = -v (Q f + P s) for the commanded omega (straight path).
  const double e = 0.05, he = -0.1, v = 0.4, dt = 1e-6;
  const double w = slidingModeOmega(e, he, v, 0.0, g);
  const double s0 = slidingSurface(e, he, g.lambda);
  const double s1 = slidingSurface(e + v * std::sin(he) * dt, he - w * dt, g.lambda);
  const double expected = -v * (g.k_switch * std::tanh(s0 / g.boundary_layer) + g.k_reach * s0);
  EXPECT_NEAR((s1 - s0) / dt, expected, 1e-5);
}

TEST(SlidingMode, BoundaryLayerSwitching) {
  EXPECT_DOUBLE_EQ(sat(3.0), 1.0);
  EXPECT_DOUBLE_EQ(sat(-0.4), -0.4);
  EXPECT_DOUBLE_EQ(switchingFunction(0.05, 0.1, Switching::kSat), 0.5);
  EXPECT_NEAR(switchingFunction(0.05, 0.1, Switching::kTanh), std::tanh(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(switchingFunction(0.001, 0.0, Switching::kTanh), 1.0);  // no layer: sign()
  EXPECT_DOUBLE_EQ(switchingFunction(-0.001, 0.0, Switching::kSat), -1.0);
  EXPECT_DOUBLE_EQ(switchingFunction(0.0, 0.0, Switching::kSat), 0.0);
}

}  // namespace
}  // namespace carbench::control

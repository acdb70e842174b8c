// Velocity and acceleration limiters.
#include <gtest/gtest.h>

#include "control/limiter.h"

namespace carbench::control {
namespace {

TEST(VelocityLimiter, PassesCommandsWithinLimits) {
  const VelocityCommand c = limitVelocity({0.5, -1.0}, 0.7, 3.0);
  EXPECT_DOUBLE_EQ(c.v, 0.5);
  EXPECT_DOUBLE_EQ(c.omega, -1.0);
}

TEST(VelocityLimiter, ScalingKeepsTurningRadius) {
  const VelocityCommand c = limitVelocity({1.4, 1.0}, 0.7, 3.0);
  EXPECT_DOUBLE_EQ(c.v, 0.7);
  EXPECT_DOUBLE_EQ(c.omega, 0.5);
  EXPECT_DOUBLE_EQ(c.v / c.omega, 1.4 / 1.0);
  const VelocityCommand r = limitVelocity({-1.0, 0.6}, 0.7, 3.0);  // reverse too
  EXPECT_DOUBLE_EQ(r.v, -0.7);
  EXPECT_NEAR(r.omega, 0.42, 1e-12);
}

TEST(VelocityLimiter, ClampsYawRate) {
  const VelocityCommand c = limitVelocity({0.3, 5.0}, 0.7, 3.0);
  EXPECT_DOUBLE_EQ(c.v, 0.3);
  EXPECT_DOUBLE_EQ(c.omega, 3.0);
  const VelocityCommand n = limitVelocity({0.0, -4.0}, 0.7, 3.0);
  EXPECT_DOUBLE_EQ(n.omega, -3.0);
  // Scaling first, then the clamp: (1.4, 8) -> (0.7, 4) -> (0.7, 3).
  const VelocityCommand b = limitVelocity({1.4, 8.0}, 0.7, 3.0);
  EXPECT_DOUBLE_EQ(b.v, 0.7);
  EXPECT_DOUBLE_EQ(b.omega, 3.0);
}

TEST(AccelerationLimiter, LimitsChangePerTick) {
  const VelocityCommand c = limitAcceleration({0.5, 2.0}, {0.0, 0.0}, 0.02, 1.0, 6.0);
  EXPECT_NEAR(c.v, 0.02, 1e-12);
  EXPECT_NEAR(c.omega, 0.12, 1e-12);
  // Braking is limited too, and small changes pass unchanged.
  const VelocityCommand d = limitAcceleration({0.0, -0.05}, {0.4, 0.0}, 0.02, 1.0, 6.0);
  EXPECT_NEAR(d.v, 0.38, 1e-12);
  EXPECT_NEAR(d.omega, -0.05, 1e-12);
}

TEST(AccelerationLimiter, ZeroDisablesAndBadDt) {
  const VelocityCommand c = limitAcceleration({0.5, 2.0}, {0.0, 0.0}, 0.02, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(c.v, 0.5);
  EXPECT_DOUBLE_EQ(c.omega, 2.0);
  const VelocityCommand only_v = limitAcceleration({0.5, 2.0}, {0.0, 0.0}, 0.02, 1.0, 0.0);
  EXPECT_NEAR(only_v.v, 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(only_v.omega, 2.0);
  const VelocityCommand no_dt = limitAcceleration({0.5, 2.0}, {0.0, 0.0}, 0.0, 1.0, 6.0);
  EXPECT_DOUBLE_EQ(no_dt.v, 0.5);
}

TEST(Limits, FullChainAndLinearPart) {
  LimitParams p;  // 0.7 m/s, 3 rad/s, 1 m/s^2, 6 rad/s^2
  const VelocityCommand c = applyLimits({1.4, 8.0}, {0.69, 2.95}, 0.02, p);
  EXPECT_DOUBLE_EQ(c.v, 0.7);
  EXPECT_DOUBLE_EQ(c.omega, 3.0);
  // A previous command outside the limits cannot leak through the acceleration limit.
  const VelocityCommand out = applyLimits({1.0, 0.0}, {2.0, 10.0}, 0.02, p);
  EXPECT_DOUBLE_EQ(out.v, 0.7);
  EXPECT_DOUBLE_EQ(out.omega, 3.0);
  EXPECT_NEAR(limitLinear(0.4, 0.1, 0.02, p), 0.12, 1e-12);
  EXPECT_DOUBLE_EQ(limitLinear(2.0, 0.7, 0.02, p), 0.7);
  p.max_linear_accel = 0.0;
  EXPECT_DOUBLE_EQ(limitLinear(0.4, 0.1, 0.02, p), 0.4);
}

}  // namespace
}  // namespace carbench::control

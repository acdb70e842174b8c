// Motor step response: the wheel speed follows a first-order lag of the target.
#include <cmath>

#include "fixture.h"

namespace carbench::sim {
namespace {

class MotorTest : public testing::MujocoTest, public ::testing::WithParamInterface<double> {};

TEST_P(MotorTest, StepReaches63PercentAtTau) {
  const double tau = GetParam();
  SimParams p = testing::quietParams();
  p.car.motor.tau_s = tau;
  Simulator s(p, 1);
  s.advance(0.2);  // settle on the floor
  const double target = 4.0;  // rad/s: small enough that the torque never saturates
  s.setWheelTargets({{target, target}});
  const core::Nanos t0 = s.now();
  double peak_torque = 0.0;
  while (s.now() < t0 + core::toNanos(tau)) {
    s.step();
    peak_torque = std::max(peak_torque, std::abs(s.data()->ctrl[0]));
  }
  const auto w = s.wheelSpeeds();
  EXPECT_LT(peak_torque, p.car.motor.max_torque_nm) << "the test needs an unsaturated step";
  EXPECT_NEAR(w[0] / target, 0.632, 0.05) << "tau = " << tau;
  EXPECT_NEAR(w[1] / target, 0.632, 0.05) << "tau = " << tau;
  // And it settles on the target.
  s.advance(6 * tau);
  EXPECT_NEAR(s.wheelSpeeds()[0], target, 0.02 * target);
  expectNoDataWarnings(s);
}

INSTANTIATE_TEST_SUITE_P(TimeConstants, MotorTest, ::testing::Values(0.04, 0.08, 0.15, 0.2));

class MotorSaturationTest : public testing::MujocoTest {};

TEST_F(MotorSaturationTest, TorqueSaturatesOnAHardStart) {
  SimParams p = testing::quietParams();
  Simulator s(p, 1);
  s.advance(0.1);
  const double wmax = p.car.maxWheelSpeedRadps();
  s.setWheelTargets({{wmax, wmax}});
  s.step();
  s.step();
  s.step();
  EXPECT_NEAR(std::abs(s.data()->ctrl[0]), p.car.motor.max_torque_nm, 1e-9);
}

}  // namespace
}  // namespace carbench::sim

// Open-loop drives on the flat floor against the kinematics, calibration errors, and slip.
#include <cmath>

#include "core/angles.h"
#include "fixture.h"

namespace carbench::sim {
namespace {

using testing::driveFor;
using testing::quietParams;

class DriveTest : public testing::MujocoTest {};

// Time of the first driver tick at or after the command's arrival.
double firstApplyTime(const DriverParams& d) {
  core::PeriodicSchedule s(d.rate_hz, d.phase_s);
  int k = 0;
  while (s.tickTime(k) < core::toNanos(d.transport_latency_s)) ++k;
  return core::toSeconds(s.tickTime(k));
}

TEST_F(DriveTest, StraightDistanceMatchesLagAndLatency) {
  SimParams p = quietParams();
  Simulator s(p, 1);
  const double v = 0.4, T = 10.0;
  driveFor(s, v, 0.0, T);
  const auto gt = s.truth();
  const double predicted = v * (T - firstApplyTime(p.driver) - p.car.motor.tau_s);
  EXPECT_NEAR(gt.pose.x, predicted, 0.02);
  EXPECT_LT(std::abs(gt.pose.y), 0.01);
  EXPECT_LT(std::abs(gt.pose.yaw), 0.005);
  expectNoDataWarnings(s);
}

TEST_F(DriveTest, LargerLeftWheelCurvesRightAsKinematicsPredict) {
  SimParams p = quietParams();
  const double dr = 0.0015;
  p.car.calibration.left_radius_error_m = dr;
  Simulator s(p, 1);
  const double v = 0.4, T = 10.0;
  driveFor(s, v, 0.0, T);
  const auto gt = s.truth();
  // Both wheels turn at v / r_nominal; the left one rolls further.
  const double r = p.car.geometry.wheel_radius_m, b = p.car.geometry.track_m;
  const double t_eff = T - firstApplyTime(p.driver) - p.car.motor.tau_s;
  const double wheel = v / r;
  const double yaw_pred = -wheel * dr / b * t_eff;
  const double speed = wheel * (r + dr / 2);
  const double radius = speed / std::abs(yaw_pred / t_eff);
  const double y_pred = -radius * (1 - std::cos(yaw_pred));
  EXPECT_LT(gt.pose.y, 0.0) << "a larger left wheel turns the car to the right";
  EXPECT_NEAR(gt.pose.yaw, yaw_pred, 0.3 * std::abs(yaw_pred));
  EXPECT_NEAR(gt.pose.y, y_pred, 0.3 * std::abs(y_pred));
}

TEST_F(DriveTest, TrackErrorChangesTheTurnRate) {
  SimParams p = quietParams();
  p.car.calibration.track_error_m = 0.003;
  Simulator s(p, 1);
  driveFor(s, 0.0, 1.0, 4.0);
  // The driver converts with the nominal track; the real, wider car turns slower by b/(b+e).
  const double expected = 1.0 * p.car.geometry.track_m / p.car.trueTrack();
  EXPECT_NEAR(s.truth().angular_velocity.z(), expected, 0.01);
  EXPECT_LT(s.truth().angular_velocity.z(), 1.0 - 0.005);
}

// Largest (wheel surface speed - body speed) during a full-torque start.
double peakSlip(SimParams p) {
  Simulator s(p, 1);
  s.advance(0.1);
  const double wmax = p.car.maxWheelSpeedRadps();
  s.setWheelTargets({{wmax, wmax}});
  double peak = 0.0;
  for (int i = 0; i < 400; ++i) {
    s.step();
    const auto gt = s.truth();
    const double surface = 0.5 * (gt.wheel_speed[0] + gt.wheel_speed[1]) * p.car.geometry.wheel_radius_m;
    peak = std::max(peak, surface - gt.linear_velocity.x());
  }
  return peak;
}

TEST_F(DriveTest, SlipperyFloorSlipsUnderFullTorque) {
  const double grippy = peakSlip(quietParams("flat"));
  const double slippery = peakSlip(quietParams("flat_slippery"));
  SimParams overridden = quietParams("flat");
  overridden.world.floor_mu = 0.3;
  const double via_param = peakSlip(overridden);
  EXPECT_LT(grippy, 0.03) << "mu 1.2 must not slip";
  EXPECT_GT(slippery, 0.15) << "mu 0.3 must slip";
  EXPECT_GT(via_param, 0.15) << "world.floor_mu = 0.3 must slip";
}

}  // namespace
}  // namespace carbench::sim

// Differential-drive kinematics as pure functions: encoder ticks to wheel travel, wheel travel
// to body motion, and exact arc integration of a pose. Lengths in metres, angles in radians,
// yaw counter-clockwise (REP-103), body x forward.
#pragma once

#include <cstdint>

#include "core/se2.h"
#include "estimation/estimator.h"

namespace carbench::estimation {

// Distance a wheel of radius `wheel_radius_m` rolls for `ticks` counts at `ticks_per_rev`
// counts per revolution (negative ticks: backwards), in m.
double ticksToDistance(std::int64_t ticks, double wheel_radius_m, int ticks_per_rev);

// The body motion of one sample: forward arc length and yaw change.
struct BodyIncrement {
  double distance_m = 0.0;  // m, along the arc travelled by the axle centre
  double yaw_rad = 0.0;     // rad, counter-clockwise
};

// Body increment from the travel of the left and right wheels (m) and the track width (m):
// distance = (left + right) / 2, yaw = (right - left) / track.
BodyIncrement bodyIncrement(double left_m, double right_m, double track_m);

// Body increment of tick changes {left, right} seen through the geometry `car`.
BodyIncrement bodyIncrementFromTicks(std::int64_t d_left, std::int64_t d_right, const CarNominal& car);

// The pose after moving `distance_m` along a circular arc that turns by `yaw_rad`, starting
// at `pose` (exact for constant wheel speeds within the sample; a straight line when
// yaw_rad = 0). The chord 2 R sin(yaw/2) = distance * sinc(yaw/2) is taken at the mean
// heading, which stays well-conditioned as yaw_rad -> 0. The result's yaw is wrapped.
core::Pose2 integrateArc(const core::Pose2& pose, double distance_m, double yaw_rad);

// Body twist from the wheel rim speeds (m/s): v = (left + right) / 2, omega = (right - left) / track.
struct BodyTwist {
  double v = 0.0;      // m/s, forward
  double omega = 0.0;  // rad/s, yaw rate
};
BodyTwist twistFromWheelSpeeds(double left_mps, double right_mps, double track_m);

// Wheel rim speeds {left, right} (m/s) that produce body twist (v, omega): the inverse of
// twistFromWheelSpeeds.
struct WheelSpeeds {
  double left_mps = 0.0;
  double right_mps = 0.0;
};
WheelSpeeds wheelSpeedsFromTwist(double v, double omega, double track_m);

// sin(x) / x, with the limit 1 at x = 0.
double sinc(double x);

}  // namespace carbench::estimation

#include "estimation/kinematics.h"

#include <cmath>

#include "core/angles.h"

namespace carbench::estimation {

double ticksToDistance(std::int64_t ticks, double wheel_radius_m, int ticks_per_rev) {
  return static_cast<double>(ticks) * (2.0 * core::kPi * wheel_radius_m / static_cast<double>(ticks_per_rev));
}

BodyIncrement bodyIncrement(double left_m, double right_m, double track_m) {
  return {0.5 * (left_m + right_m), (right_m - left_m) / track_m};
}

BodyIncrement bodyIncrementFromTicks(std::int64_t d_left, std::int64_t d_right, const CarNominal& car) {
  return bodyIncrement(ticksToDistance(d_left, car.wheel_radius_m, car.ticks_per_rev),
                       ticksToDistance(d_right, car.wheel_radius_m, car.ticks_per_rev), car.track_m);
}

double sinc(double x) {
  // Below 1e-4 the Taylor series to x^4 is exact in double precision.
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

core::Pose2 integrateArc(const core::Pose2& pose, double distance_m, double yaw_rad) {
  const double chord = distance_m * sinc(0.5 * yaw_rad);
  const double heading = pose.yaw + 0.5 * yaw_rad;
  return {pose.x + chord * std::cos(heading), pose.y + chord * std::sin(heading), core::wrapAngle(pose.yaw + yaw_rad)};
}

BodyTwist twistFromWheelSpeeds(double left_mps, double right_mps, double track_m) {
  return {0.5 * (left_mps + right_mps), (right_mps - left_mps) / track_m};
}

WheelSpeeds wheelSpeedsFromTwist(double v, double omega, double track_m) {
  return {v - 0.5 * omega * track_m, v + 0.5 * omega * track_m};
}

}  // namespace carbench::estimation

// Angle helpers. All angles are radians; yaw follows REP-103 (counter-clockwise about +z).
#pragma once

#include <cmath>
#include <numbers>

namespace carbench::core {

inline constexpr double kPi = std::numbers::pi;

inline constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

// Wraps an angle to [-pi, pi).
inline double wrapAngle(double a) {
  double w = std::fmod(a + kPi, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  return w - kPi;
}

// Shortest signed difference a - b, in [-pi, pi): correct across the +-pi seam.
inline double angleDiff(double a, double b) { return wrapAngle(a - b); }

}  // namespace carbench::core

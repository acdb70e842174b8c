// Planar poses (SE(2)): x, y in metres, yaw in radians.
#pragma once

#include <cmath>

#include "core/angles.h"

namespace carbench::core {

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  // this * other: other expressed in this pose's frame, mapped to the parent frame.
  Pose2 compose(const Pose2& other) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * other.x - s * other.y, y + s * other.x + c * other.y, wrapAngle(yaw + other.yaw)};
  }
  Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-c * x - s * y, s * x - c * y, wrapAngle(-yaw)};
  }
  // Pose of `other` seen from this pose: inverse() * other.
  Pose2 between(const Pose2& other) const { return inverse().compose(other); }
};

}  // namespace carbench::core

#include "render/follow_camera.h"

#include <cmath>

#include "core/angles.h"

namespace carbench::render {

FreeCamera followCamera(FollowState& s, const core::Pose2& car, double dt_s, const RenderOptions& o) {
  if (!s.initialised) {
    s = {true, car.x, car.y, car.yaw};
  } else {
    const double a = o.follow_smoothing_s <= 0 ? 1.0 : 1.0 - std::exp(-dt_s / o.follow_smoothing_s);
    s.x += a * (car.x - s.x);
    s.y += a * (car.y - s.y);
    s.yaw = core::wrapAngle(s.yaw + a * core::angleDiff(car.yaw, s.yaw));
  }
  constexpr double kAhead = 0.3;  // m: show more of the track in front than behind
  constexpr double kRadToDeg = 57.29577951308232;
  FreeCamera c;
  c.lookat = {s.x + kAhead * std::cos(s.yaw), s.y + kAhead * std::sin(s.yaw), 0.05};
  c.distance = o.follow_distance_m;
  c.azimuth_deg = s.yaw * kRadToDeg;
  c.elevation_deg = o.follow_elevation_deg;
  c.fovy_deg = 45.0;
  return c;
}

}  // namespace carbench::render

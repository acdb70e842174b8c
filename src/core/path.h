// A timed reference path, as the trajectory generator produces it and the controllers and the
// scorer consume it (nav_msgs/Path with arc length, curvature and a time for every pose).
#pragma once

#include <vector>

namespace carbench::core {

struct PathPoint {
  double x = 0.0;      // m, world (map) frame
  double y = 0.0;      // m
  double yaw = 0.0;    // rad, heading of the tangent
  double s = 0.0;      // m, arc length from the start
  double kappa = 0.0;  // 1/m, signed curvature (positive turns left)
  double v = 0.0;      // m/s, reference speed here
  double t = 0.0;      // s, reference time of arrival, from the start of the path
};

struct Path {
  std::vector<PathPoint> points;

  bool empty() const { return points.empty(); }
  double length() const { return points.empty() ? 0.0 : points.back().s; }
  double duration() const { return points.empty() ? 0.0 : points.back().t; }
};

}  // namespace carbench::core

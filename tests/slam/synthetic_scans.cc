#include "slam/synthetic_scans.h"

#include <cmath>
#include <limits>

namespace carbench::slam::test {

std::vector<Segment> roomWorld() {
  return {{-4, -3, 4, -3}, {4, -3, 4, 3}, {4, 3, -4, 3}, {-4, 3, -4, -3},
          {-1, -3, -1, -1.5}, {2, 3, 2, 1}, {-4, 1, -2.5, 1}, {1.5, -1, 2.5, -1}, {2.5, -1, 2.5, -2}};
}

std::vector<Segment> corridorWorld() { return {{-50, -1, 50, -1}, {-50, 1, 50, 1}}; }

std::vector<Segment> loopWorld() {
  return {{-5, -5, 5, -5}, {5, -5, 5, 5}, {5, 5, -5, 5}, {-5, 5, -5, -5},
          {-3, -3, 3, -3}, {3, -3, 3, 3}, {3, 3, -3, 3}, {-3, 3, -3, -3},
          // features so that the corridor legs are not degenerate
          {-1, -5, -1, -4.4}, {1.5, 5, 1.5, 4.3}, {5, 0.5, 4.4, 0.5}, {-5, -1.5, -4.5, -1.5},
          {0.5, -3, 0.5, -3.5}, {3, 1.5, 3.6, 1.5}, {-2, 3, -2, 3.5}, {-3, -0.5, -3.5, -0.5}};
}

core::LaserScan castScan(const std::vector<Segment>& world, const core::Pose2& pose, int beams, double fov,
                         double max_range) {
  core::LaserScan s;
  s.angle_min = -fov / 2;
  s.angle_increment = fov / beams;
  s.angle_max = s.angle_min + (beams - 1) * s.angle_increment;
  s.range_min = 0.05;
  s.range_max = max_range;
  s.ranges.resize(static_cast<std::size_t>(beams));
  for (int i = 0; i < beams; ++i) {
    const double a = pose.yaw + s.angle_min + i * s.angle_increment;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& g : world) {
      const double ex = g.x1 - g.x0, ey = g.y1 - g.y0;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double wx = g.x0 - pose.x, wy = g.y0 - pose.y;
      const double t = (wx * ey - wy * ex) / den;
      const double u = (wx * dy - wy * dx) / den;
      if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
    }
    s.ranges[static_cast<std::size_t>(i)] = best <= max_range ? static_cast<float>(best) : std::numeric_limits<float>::infinity();
  }
  return s;
}

}  // namespace carbench::slam::test

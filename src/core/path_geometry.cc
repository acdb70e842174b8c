#include "core/path_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.h"

namespace carbench::core {

PathProjection projectOntoPath(const Path& path, double x, double y, std::size_t hint, std::size_t back,
                               std::size_t ahead) {
  PathProjection best;
  const auto& p = path.points;
  if (p.empty()) return best;
  if (p.size() == 1) {
    best.x = p[0].x;
    best.y = p[0].y;
    best.yaw = p[0].yaw;
    best.s = p[0].s;
    best.distance = std::hypot(x - p[0].x, y - p[0].y);
    best.lateral = -std::sin(p[0].yaw) * (x - p[0].x) + std::cos(p[0].yaw) * (y - p[0].y);
    return best;
  }
  const std::size_t last_segment = p.size() - 2;
  hint = std::min(hint, last_segment);
  const std::size_t lo = hint > back ? hint - back : 0;
  const std::size_t hi = std::min(last_segment, hint + std::min(ahead, p.size()));
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = lo; i <= hi; ++i) {
    const double ax = p[i].x, ay = p[i].y;
    const double dx = p[i + 1].x - ax, dy = p[i + 1].y - ay;
    const double len2 = dx * dx + dy * dy;
    double f = len2 > 0.0 ? ((x - ax) * dx + (y - ay) * dy) / len2 : 0.0;
    f = std::clamp(f, 0.0, 1.0);
    const double px = ax + f * dx, py = ay + f * dy;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = i;
      best.fraction = f;
      best.x = px;
      best.y = py;
    }
  }
  const auto& a = p[best.segment];
  const auto& b = p[best.segment + 1];
  const double f = best.fraction;
  best.s = a.s + f * (b.s - a.s);
  best.yaw = wrapAngle(a.yaw + f * angleDiff(b.yaw, a.yaw));
  best.kappa = a.kappa + f * (b.kappa - a.kappa);
  best.distance = std::sqrt(best_d2);
  // Sign from the segment direction: positive to the left.
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double cross = dx * (y - best.y) - dy * (x - best.x);
  best.lateral = cross >= 0.0 ? best.distance : -best.distance;
  return best;
}

PathPoint interpolateAtS(const Path& path, double s, std::size_t hint) {
  const auto& p = path.points;
  if (p.empty()) return {};
  if (s <= p.front().s) return p.front();
  if (s >= p.back().s) return p.back();
  std::size_t i = std::min(hint, p.size() - 2);
  while (i > 0 && p[i].s > s) --i;
  while (i + 1 < p.size() - 1 && p[i + 1].s < s) ++i;
  const auto& a = p[i];
  const auto& b = p[i + 1];
  const double f = b.s > a.s ? (s - a.s) / (b.s - a.s) : 0.0;
  PathPoint out;
  out.x = a.x + f * (b.x - a.x);
  out.y = a.y + f * (b.y - a.y);
  out.yaw = wrapAngle(a.yaw + f * angleDiff(b.yaw, a.yaw));
  out.s = s;
  out.kappa = a.kappa + f * (b.kappa - a.kappa);
  out.v = a.v + f * (b.v - a.v);
  out.t = a.t + f * (b.t - a.t);
  return out;
}

}  // namespace carbench::core

#include "slam/grid_mapper.h"

#include <algorithm>
#include <cmath>

namespace carbench::slam {

core::OccupancyGrid GridMapper::build(const std::vector<MapScan>& scans) const {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& s : scans) {
    x0 = std::min(x0, s.pose.x);
    y0 = std::min(y0, s.pose.y);
    x1 = std::max(x1, s.pose.x);
    y1 = std::max(y1, s.pose.y);
    for (const auto& p : transformPoints(s.points, s.pose)) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
  }
  if (scans.empty()) return core::OccupancyGrid(1, 1, params_.resolution_m, {});
  const double res = params_.resolution_m;
  const core::Pose2 origin{std::floor((x0 - params_.margin_m) / res) * res, std::floor((y0 - params_.margin_m) / res) * res, 0.0};
  const int w = static_cast<int>(std::ceil((x1 + params_.margin_m - origin.x) / res)) + 1;
  const int h = static_cast<int>(std::ceil((y1 + params_.margin_m - origin.y) / res)) + 1;
  return build(scans, core::OccupancyGrid(w, h, res, origin));
}

core::OccupancyGrid GridMapper::build(const std::vector<MapScan>& scans, const core::OccupancyGrid& geometry) const {
  core::OccupancyGrid grid = geometry;
  std::vector<float> lo(grid.data.size(), 0.0f);
  std::vector<std::uint8_t> seen(grid.data.size(), 0);
  const float clamp = static_cast<float>(params_.log_odds_clamp);
  auto add = [&](int cx, int cy, double v) {
    if (!grid.inside(cx, cy)) return;
    const std::size_t i = grid.index(cx, cy);
    lo[i] = std::clamp(lo[i] + static_cast<float>(v), -clamp, clamp);
    seen[i] = 1;
  };
  for (const auto& s : scans) {
    int sx, sy;
    grid.worldToCell(s.pose.x, s.pose.y, &sx, &sy);
    for (const auto& p : transformPoints(s.points, s.pose)) {
      int ex, ey;
      grid.worldToCell(p.x(), p.y(), &ex, &ey);
      // From the sensor cell to the end cell (exclusive): free space.
      core::traceCells(sx, sy, ex, ey, [&](int x, int y) { add(x, y, params_.log_odds_miss); });
      add(ex, ey, params_.log_odds_hit);
    }
  }
  const double l_occ = std::log(params_.occupied_prob / (1.0 - params_.occupied_prob));
  const double l_free = std::log(params_.free_prob / (1.0 - params_.free_prob));
  for (std::size_t i = 0; i < grid.data.size(); ++i) {
    if (!seen[i]) {
      grid.data[i] = core::OccupancyGrid::kUnknown;
    } else if (lo[i] > l_occ) {
      grid.data[i] = core::OccupancyGrid::kOccupied;
    } else if (lo[i] < l_free) {
      grid.data[i] = core::OccupancyGrid::kFree;
    } else {
      grid.data[i] = core::OccupancyGrid::kUnknown;
    }
  }
  return grid;
}

double mapIou(const core::OccupancyGrid& estimate, const core::OccupancyGrid& truth, int threshold) {
  long inter = 0, uni = 0;
  for (int cy = 0; cy < truth.height; ++cy) {
    for (int cx = 0; cx < truth.width; ++cx) {
      double x, y;
      truth.cellToWorld(cx, cy, &x, &y);
      int ex, ey;
      estimate.worldToCell(x, y, &ex, &ey);
      // Only where the estimate has seen: walls' hidden interiors are not a mapping error.
      if (!estimate.inside(ex, ey) || estimate.at(ex, ey) == core::OccupancyGrid::kUnknown) continue;
      const bool a = estimate.occupied(ex, ey, threshold);
      const bool b = truth.at(cx, cy) >= threshold;
      inter += (a && b) ? 1 : 0;
      uni += (a || b) ? 1 : 0;
    }
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace carbench::slam

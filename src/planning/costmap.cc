#include "planning/costmap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace carbench::planning {
namespace {

constexpr double kFar = 1e12;

// Felzenszwalb-Huttenlocher 1-D squared distance transform: d[q] = min_p (q - p)^2 + f[p].
void edt1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    const double fq = f[q] + static_cast<double>(q) * q;
    double s = (fq - (f[v[k]] + static_cast<double>(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = (fq - (f[v[k]] + static_cast<double>(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

double FootprintParams::inscribedRadius() const {
  if (circle()) return radius_m + safety_margin_m;
  const double front = length_m / 2 + offset_x_m, back = length_m / 2 - offset_x_m;
  return std::min({front, back, width_m / 2}) + safety_margin_m;
}

double FootprintParams::circumscribedRadius() const {
  if (circle()) return radius_m + safety_margin_m;
  const double x = length_m / 2 + std::abs(offset_x_m);
  return std::hypot(x, width_m / 2) + safety_margin_m;
}

std::vector<float> squaredDistanceTransform(const std::vector<std::uint8_t>& seed, int width, int height) {
  std::vector<float> out(seed.size());
  const int n = std::max(width, height);
  std::vector<double> f(n), d(n), z(n + 1), col(seed.size());
  std::vector<int> v(n);
  // Columns first, then rows.
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) f[y] = seed[static_cast<std::size_t>(y) * width + x] ? 0.0 : kFar;
    edt1d(f.data(), height, d.data(), v.data(), z.data());
    for (int y = 0; y < height; ++y) col[static_cast<std::size_t>(y) * width + x] = d[y];
  }
  for (int y = 0; y < height; ++y) {
    const double* row = col.data() + static_cast<std::size_t>(y) * width;
    std::copy(row, row + width, f.begin());
    edt1d(f.data(), width, d.data(), v.data(), z.data());
    for (int x = 0; x < width; ++x) out[static_cast<std::size_t>(y) * width + x] = static_cast<float>(std::min(d[x], kFar));
  }
  return out;
}

core::OccupancyGrid resampleAndExtend(const core::OccupancyGrid& map, double resolution_m,
                                      const std::vector<core::Pose2>& include, double margin_m) {
  if (map.origin.yaw != 0.0) throw std::invalid_argument("resampleAndExtend: rotated maps are not supported");
  double x0 = map.origin.x, y0 = map.origin.y;
  double x1 = x0 + map.width * map.resolution, y1 = y0 + map.height * map.resolution;
  for (const auto& p : include) {
    x0 = std::min(x0, p.x - margin_m);
    y0 = std::min(y0, p.y - margin_m);
    x1 = std::max(x1, p.x + margin_m);
    y1 = std::max(y1, p.y + margin_m);
  }
  // Keep the source's cell lattice where it is (no half-cell shifts of the obstacles).
  x0 = map.origin.x - std::ceil((map.origin.x - x0) / resolution_m - 1e-9) * resolution_m;
  y0 = map.origin.y - std::ceil((map.origin.y - y0) / resolution_m - 1e-9) * resolution_m;
  const int w = std::max(1, static_cast<int>(std::ceil((x1 - x0) / resolution_m - 1e-9)));
  const int h = std::max(1, static_cast<int>(std::ceil((y1 - y0) / resolution_m - 1e-9)));
  core::OccupancyGrid out(w, h, resolution_m, {x0, y0, 0.0}, core::OccupancyGrid::kFree);
  for (int cy = 0; cy < h; ++cy) {
    for (int cx = 0; cx < w; ++cx) {
      double x, y;
      out.cellToWorld(cx, cy, &x, &y);
      int sx, sy;
      map.worldToCell(x, y, &sx, &sy);
      if (map.inside(sx, sy)) out.at(cx, cy) = map.at(sx, sy);
    }
  }
  return out;
}

Costmap::Costmap(const core::OccupancyGrid& static_map, double inscribed_radius_m, const CostmapParams& params)
    : params_(params), inscribed_(inscribed_radius_m), grid_(static_map) {
  if (grid_.width <= 0 || grid_.height <= 0) throw std::invalid_argument("Costmap: empty map");
  const std::size_t n = grid_.data.size();
  static_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) static_[i] = grid_.data[i] >= 65 ? 1 : 0;
  obstacle_ = static_;
  cost_.assign(n, 0);
  recompute();
}

void Costmap::clearScan() {
  for (int c : scan_cells_) obstacle_[c] = static_[c];
  scan_cells_.clear();
  recompute();
}

void Costmap::clearScanWithin(double x, double y, double radius_m) {
  const double r2 = radius_m * radius_m;
  auto near = [&](int c) {
    double cx, cy;
    grid_.cellToWorld(c % grid_.width, c / grid_.width, &cx, &cy);
    return (cx - x) * (cx - x) + (cy - y) * (cy - y) <= r2;
  };
  std::vector<int> kept;
  for (int c : scan_cells_) {
    if (!near(c)) {
      kept.push_back(c);
      continue;
    }
    obstacle_[c] = static_[c];
    if (!memory_.empty()) memory_[c] = 0;
  }
  if (kept.size() == scan_cells_.size()) return;
  scan_cells_ = std::move(kept);
  recompute();
}

void Costmap::updateScan(const core::LaserScan& scan, const core::Pose2& laser_pose) {
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r > params_.obstacle_range_m) continue;
    const double a = laser_pose.yaw + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    pts.emplace_back(laser_pose.x + r * std::cos(a), laser_pose.y + r * std::sin(a));
  }
  updatePoints(pts);
}

void Costmap::updatePoints(const std::vector<std::pair<double, double>>& points) {
  for (int c : scan_cells_) obstacle_[c] = static_[c];
  scan_cells_.clear();
  if (params_.use_scan) {
    for (const auto& [x, y] : points) {
      int cx, cy;
      grid_.worldToCell(x, y, &cx, &cy);
      if (!grid_.inside(cx, cy)) continue;
      const int idx = static_cast<int>(grid_.index(cx, cy));
      if (obstacle_[idx]) continue;
      obstacle_[idx] = 1;
      scan_cells_.push_back(idx);
    }
  }
  recompute();
}

void Costmap::updateRays(const std::vector<Ray>& rays) {
  if (!params_.scan_memory) {
    std::vector<std::pair<double, double>> pts;
    pts.reserve(rays.size());
    for (const auto& r : rays) {
      if (r.hit) pts.emplace_back(r.x, r.y);
    }
    updatePoints(pts);
    return;
  }
  if (!params_.use_scan) return;
  // memory_ counts evidence per cell: a hit adds kHitEvidence (up to kMaxEvidence), a beam
  // passing through takes 1 away; obstacle_ = static_ | (memory_ > 0). A surface cell that
  // beams hit scan after scan survives the beams that graze it on their way past.
  constexpr int kHitEvidence = 3, kMaxEvidence = 9;
  const int w = grid_.width;
  if (memory_.size() != obstacle_.size()) memory_.assign(obstacle_.size(), 0);
  for (const auto& r : rays) {
    int x0, y0, x1, y1;
    grid_.worldToCell(r.ox, r.oy, &x0, &y0);
    grid_.worldToCell(r.x, r.y, &x1, &y1);
    core::traceCells(x0, y0, x1, y1, [&](int x, int y) {
      if (!grid_.inside(x, y)) return;
      std::int8_t& m = memory_[static_cast<std::size_t>(y) * w + x];
      if (m > 0) --m;
    });
  }
  // Marks after all clearing, so a beam of this scan never clears another one's hit.
  for (const auto& r : rays) {
    int cx, cy;
    grid_.worldToCell(r.x, r.y, &cx, &cy);
    if (!r.hit || !grid_.inside(cx, cy)) continue;
    std::int8_t& m = memory_[static_cast<std::size_t>(cy) * w + cx];
    m = static_cast<std::int8_t>(std::min(kMaxEvidence, m + kHitEvidence));
  }
  scan_cells_.clear();
  for (std::size_t i = 0; i < obstacle_.size(); ++i) {
    obstacle_[i] = static_[i] || memory_[i] > 0;
    if (obstacle_[i] && !static_[i]) scan_cells_.push_back(static_cast<int>(i));
  }
  recompute();
}

void Costmap::recompute() {
  const std::vector<float> d2 = squaredDistanceTransform(obstacle_, grid_.width, grid_.height);
  distance_.resize(d2.size());
  const double res = grid_.resolution;
  for (std::size_t i = 0; i < d2.size(); ++i) {
    const double d = d2[i] >= 0.5 * kFar ? 1e6 : std::sqrt(static_cast<double>(d2[i])) * res;
    distance_[i] = static_cast<float>(d);
    std::uint8_t c = 0;
    if (obstacle_[i]) c = kLethal;
    else if (d <= inscribed_) c = kInscribed;
    else if (d < params_.inflation_radius_m) c = static_cast<std::uint8_t>(std::lround(252.0 * std::exp(-params_.cost_scaling_factor * (d - inscribed_))));
    cost_[i] = c;
  }
}

double Costmap::distanceAt(double x, double y) const {
  int cx, cy;
  grid_.worldToCell(x, y, &cx, &cy);
  return grid_.inside(cx, cy) ? distance(cx, cy) : 0.0;
}

double footprintClearance(const Costmap& costmap, const FootprintParams& fp, const core::Pose2& pose, double search_m) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const bool circle = fp.circle();
  const double ox = circle ? 0.0 : fp.offset_x_m;
  const double cxw = pose.x + c * ox, cyw = pose.y + s * ox;
  const double half_l = fp.length_m / 2, half_w = fp.width_m / 2;
  const double outer = circle ? fp.radius_m : std::hypot(half_l, half_w);
  const double inner = circle ? fp.radius_m : std::min(half_l, half_w);
  const double res = costmap.resolution();
  int ccx, ccy;
  costmap.grid().worldToCell(cxw, cyw, &ccx, &ccy);
  if (!costmap.inside(ccx, ccy)) return -1.0;  // off the map counts as a collision
  const double dc = costmap.distance(ccx, ccy);
  // The centre's distance bounds the answer: fast paths far from and deep inside obstacles.
  if (dc - outer - res > search_m) return search_m;
  if (circle) return std::min(search_m, dc - fp.radius_m - res / 2);
  if (dc + res < inner - res) return dc - inner - res / 2;
  const int r = static_cast<int>(std::ceil((outer + search_m) / res)) + 1;
  double best = search_m + res / 2;
  for (int y = std::max(0, ccy - r); y <= std::min(costmap.height() - 1, ccy + r); ++y) {
    for (int x = std::max(0, ccx - r); x <= std::min(costmap.width() - 1, ccx + r); ++x) {
      if (!costmap.obstacle(x, y)) continue;
      double wx, wy;
      costmap.grid().cellToWorld(x, y, &wx, &wy);
      const double dx = wx - cxw, dy = wy - cyw;
      const double lx = std::abs(c * dx + s * dy) - half_l, ly = std::abs(-s * dx + c * dy) - half_w;
      const double d = (lx <= 0 && ly <= 0) ? std::max(lx, ly) : std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
      best = std::min(best, d);
    }
  }
  return std::min(search_m, best - res / 2);
}

}  // namespace carbench::planning

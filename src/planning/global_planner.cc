#include "planning/global_planner.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "core/angles.h"

namespace carbench::planning {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

struct Node {
  float f;
  int idx;
  bool operator>(const Node& o) const { return f != o.f ? f > o.f : idx > o.idx; }
};

// Cells under the segment a-b (sampled every quarter cell), inclusive of both ends.
template <class Fn>
bool alongSegment(const Costmap& cm, double ax, double ay, double bx, double by, Fn&& fn) {
  const double len = std::hypot(bx - ax, by - ay);
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * cm.resolution()))));
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    int cx, cy;
    cm.grid().worldToCell(ax + t * (bx - ax), ay + t * (by - ay), &cx, &cy);
    if (!cm.inside(cx, cy) || !fn(cx, cy)) return false;
  }
  return true;
}

}  // namespace

const char* planStatusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kStartOutsideMap: return "start outside the map";
    case PlanStatus::kGoalOutsideMap: return "goal outside the map";
    case PlanStatus::kGoalInObstacle: return "goal inside an obstacle (closer than the robot's inscribed radius)";
    case PlanStatus::kNoPath: return "no path to the goal";
  }
  return "unknown";
}

double polylineLength(const core::Path& path) {
  double len = 0;
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    len += std::hypot(path.points[i].x - path.points[i - 1].x, path.points[i].y - path.points[i - 1].y);
  }
  return len;
}

void fillPathGeometry(core::Path& path) {
  auto& p = path.points;
  const std::size_t n = p.size();
  if (n == 0) return;
  p[0].s = 0;
  for (std::size_t i = 1; i < n; ++i) p[i].s = p[i - 1].s + std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(n - 1, i + 1);
    if (a != b) p[i].yaw = std::atan2(p[b].y - p[a].y, p[b].x - p[a].x);
    else if (n == 1) p[i].yaw = 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(n - 1, i + 1);
    const double ds = p[b].s - p[a].s;
    p[i].kappa = ds > 1e-9 ? core::angleDiff(p[b].yaw, p[a].yaw) / ds : 0.0;
  }
}

bool pathBlocked(const Costmap& cm, const core::Path& path, std::size_t from, double horizon_m) {
  if (from >= path.points.size()) return false;
  const double s0 = path.points[from].s;
  for (std::size_t i = from; i < path.points.size() && path.points[i].s - s0 <= horizon_m; ++i) {
    int cx, cy;
    cm.grid().worldToCell(path.points[i].x, path.points[i].y, &cx, &cy);
    if (!cm.inside(cx, cy)) continue;
    if (cm.cost(cx, cy) >= Costmap::kInscribed) return true;
  }
  return false;
}

namespace {

// A cell the robot may cross: closer to an obstacle than the inscribed radius only within
// start_escape_m of the start cell (the robot may start in the inflated band), never lethal.
class Traversability {
 public:
  Traversability(const Costmap& cm, int sx, int sy, double start_escape_m)
      : cm_(cm), sx_(sx), sy_(sy), escape2_(std::pow(start_escape_m / cm.resolution(), 2)) {}
  bool operator()(int x, int y) const {
    const std::uint8_t c = cm_.cost(x, y);
    if (c < Costmap::kInscribed) return true;
    if (c == Costmap::kLethal) return false;
    const double dx = x - sx_, dy = y - sy_;
    return dx * dx + dy * dy <= escape2_;
  }

 private:
  const Costmap& cm_;
  int sx_, sy_;
  double escape2_;
};

// Distance field bilinearly interpolated between cell centres, and its gradient.
double distanceBilinear(const Costmap& cm, double x, double y, double* gx, double* gy) {
  const auto& g = cm.grid();
  const double res = g.resolution;
  const double fx = (x - g.origin.x) / res - 0.5, fy = (y - g.origin.y) / res - 0.5;
  const int x0 = std::clamp(static_cast<int>(std::floor(fx)), 0, std::max(0, cm.width() - 2));
  const int y0 = std::clamp(static_cast<int>(std::floor(fy)), 0, std::max(0, cm.height() - 2));
  const int x1 = std::min(x0 + 1, cm.width() - 1), y1 = std::min(y0 + 1, cm.height() - 1);
  const double u = std::clamp(fx - x0, 0.0, 1.0), v = std::clamp(fy - y0, 0.0, 1.0);
  const double d00 = cm.distance(x0, y0), d10 = cm.distance(x1, y0), d01 = cm.distance(x0, y1), d11 = cm.distance(x1, y1);
  *gx = ((1 - v) * (d10 - d00) + v * (d11 - d01)) / res;
  *gy = ((1 - u) * (d01 - d00) + u * (d11 - d10)) / res;
  return (1 - u) * (1 - v) * d00 + u * (1 - v) * d10 + (1 - u) * v * d01 + u * v * d11;
}

void refinePath(const Costmap& cm, const GlobalPlannerParams& params, std::vector<std::pair<double, double>>* pts,
                const Traversability& traversable) {
  auto& p = *pts;
  if (p.size() < 3 || params.refine_iterations <= 0) return;
  const double res = cm.resolution();
  const double step_max = 0.5 * res;
  std::vector<std::pair<double, double>> next = p;
  for (int it = 0; it < params.refine_iterations; ++it) {
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      double gx, gy;
      const double d = distanceBilinear(cm, p[i].first, p[i].second, &gx, &gy);
      double dx = params.refine_smoothing * (0.5 * (p[i - 1].first + p[i + 1].first) - p[i].first);
      double dy = params.refine_smoothing * (0.5 * (p[i - 1].second + p[i + 1].second) - p[i].second);
      const double gn = std::hypot(gx, gy);
      if (d < params.refine_clearance_m && gn > 1e-6) {
        const double push = std::min(step_max, 0.5 * (params.refine_clearance_m - d));
        dx += push * gx / gn;
        dy += push * gy / gn;
      }
      const double len = std::hypot(dx, dy);
      if (len > step_max) {
        dx *= step_max / len;
        dy *= step_max / len;
      }
      next[i] = {p[i].first + dx, p[i].second + dy};
      int cx, cy;
      cm.grid().worldToCell(next[i].first, next[i].second, &cx, &cy);
      if (!cm.inside(cx, cy) || !traversable(cx, cy)) next[i] = p[i];
    }
    p.swap(next);
    next.front() = p.front();
    next.back() = p.back();
  }
}

// Waypoints of a cell path: the start, the inner cell centres, the goal.
std::vector<std::pair<double, double>> cellWaypoints(const Costmap& cm, const std::vector<std::pair<int, int>>& cells,
                                                     const core::Pose2& start, const core::Pose2& goal) {
  std::vector<std::pair<double, double>> pts;
  pts.emplace_back(start.x, start.y);
  for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
    double x, y;
    cm.grid().cellToWorld(cells[i].first, cells[i].second, &x, &y);
    pts.emplace_back(x, y);
  }
  pts.emplace_back(goal.x, goal.y);
  return pts;
}

// Replaces stretches of `pts` by straight shortcuts that stay on traversable cells and never
// pass a cell costlier than the worst of the stretch they replace.
std::vector<std::pair<double, double>> shortcut(const Costmap& cm, const std::vector<std::pair<double, double>>& pts,
                                                const Traversability& traversable) {
  // Worst cost met on the raw path up to each point (the prefix maximum is not enough: use
  // the maximum over the replaced stretch, computed incrementally).
  std::vector<int> pc(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int cx, cy;
    cm.grid().worldToCell(pts[i].first, pts[i].second, &cx, &cy);
    pc[i] = cm.cost(cx, cy);
  }
  std::vector<std::pair<double, double>> kept{pts[0]};
  std::size_t i = 0;
  while (i + 1 < pts.size()) {
    std::size_t best = i + 1;
    int stretch_max = std::max(pc[i], pc[i + 1]);
    for (std::size_t j = i + 2; j < pts.size(); ++j) {
      stretch_max = std::max(stretch_max, pc[j]);
      const int limit = std::max(stretch_max, 1);
      const bool ok = alongSegment(cm, pts[i].first, pts[i].second, pts[j].first, pts[j].second, [&](int x, int y) {
        return traversable(x, y) && cm.cost(x, y) <= limit;
      });
      if (ok) best = j;
      else if (j > best + 8) break;  // far past the last visible point: stop looking
    }
    kept.push_back(pts[best]);
    i = best;
  }
  return kept;
}

// The polyline through `pts` resampled every ds_m (or slightly less, per leg).
std::vector<std::pair<double, double>> resample(const std::vector<std::pair<double, double>>& pts, double ds_m) {
  std::vector<std::pair<double, double>> dense{pts[0]};
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double dx = pts[i].first - pts[i - 1].first, dy = pts[i].second - pts[i - 1].second;
    const int k = std::max(1, static_cast<int>(std::ceil(std::hypot(dx, dy) / ds_m)));
    for (int j = 1; j <= k; ++j) dense.emplace_back(pts[i - 1].first + dx * j / k, pts[i - 1].second + dy * j / k);
  }
  return dense;
}

// The path through `pts`, legs longer than ds_m subdivided, with its geometry filled in; a
// one-point path takes the goal's yaw.
core::Path toPath(const std::vector<std::pair<double, double>>& pts, double ds_m, double goal_yaw) {
  core::Path path;
  path.points.push_back({pts[0].first, pts[0].second, 0, 0, 0, 0, 0});
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double dx = pts[i].first - pts[i - 1].first, dy = pts[i].second - pts[i - 1].second;
    const double len = std::hypot(dx, dy);
    const int k = std::max(1, static_cast<int>(std::ceil(len / ds_m)));
    for (int j = 1; j <= k; ++j) {
      const double t = static_cast<double>(j) / k;
      path.points.push_back({pts[i - 1].first + t * dx, pts[i - 1].second + t * dy, 0, 0, 0, 0, 0});
    }
  }
  fillPathGeometry(path);
  if (path.points.size() == 1) path.points[0].yaw = goal_yaw;
  return path;
}

}  // namespace

PlanStatus GlobalPlanner::checkEndpoints(const Costmap& cm, int sx, int sy, int gx, int gy) {
  if (!cm.inside(sx, sy)) return PlanStatus::kStartOutsideMap;
  if (!cm.inside(gx, gy)) return PlanStatus::kGoalOutsideMap;
  if (cm.cost(gx, gy) >= Costmap::kInscribed) return PlanStatus::kGoalInObstacle;
  return PlanStatus::kOk;
}

void GlobalPlanner::prepareScratch(std::size_t n) {
  if (g_.size() != n) {
    g_.assign(n, 0.0f);
    parent_.assign(n, -1);
    closed_stamp_.assign(n, 0);
    open_stamp_.assign(n, 0);
    stamp_ = 0;
  }
  ++stamp_;
}

bool GlobalPlanner::search(const Costmap& cm, int sx, int sy, int gx, int gy, PlanResult* out) {
  const int w = cm.width(), h = cm.height();
  prepareScratch(static_cast<std::size_t>(w) * h);
  const double res = cm.resolution();
  const Traversability traversable(cm, sx, sy, params_.start_escape_m);
  auto heuristic = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    return static_cast<float>((std::max(dx, dy) + (kSqrt2 - 1) * std::min(dx, dy)) * res);
  };
  std::priority_queue<Node, std::vector<Node>, std::greater<>> open;
  const int start_idx = sy * w + sx, goal_idx = gy * w + gx;
  g_[start_idx] = 0;
  parent_[start_idx] = -1;
  open_stamp_[start_idx] = stamp_;
  open.push({heuristic(sx, sy), start_idx});
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!open.empty()) {
    const Node node = open.top();
    open.pop();
    if (closed_stamp_[node.idx] == stamp_) continue;
    closed_stamp_[node.idx] = stamp_;
    if (++out->expansions > params_.max_expansions) return false;
    if (node.idx == goal_idx) {
      for (int i = goal_idx; i >= 0; i = parent_[i]) out->cells.emplace_back(i % w, i / w);
      std::reverse(out->cells.begin(), out->cells.end());
      return true;
    }
    const int x = node.idx % w, y = node.idx / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + kDx[k], ny = y + kDy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int ni = ny * w + nx;
      if (closed_stamp_[ni] == stamp_ || !traversable(nx, ny)) continue;
      // No corner cutting between two blocked cells.
      if (k >= 4 && !traversable(x + kDx[k], y) && !traversable(x, y + kDy[k])) continue;
      const double step = (k < 4 ? 1.0 : kSqrt2) * res;
      const double c = std::min<int>(cm.cost(nx, ny), 252);
      const float g = static_cast<float>(g_[node.idx] + step * (1.0 + params_.cost_weight * c / 252.0));
      if (open_stamp_[ni] == stamp_ && g >= g_[ni]) continue;
      open_stamp_[ni] = stamp_;
      g_[ni] = g;
      parent_[ni] = node.idx;
      open.push({g + heuristic(nx, ny), ni});
    }
  }
  return false;
}

PlanResult GlobalPlanner::plan(const Costmap& cm, const core::Pose2& start, const core::Pose2& goal) {
  PlanResult out;
  int sx, sy, gx, gy;
  cm.grid().worldToCell(start.x, start.y, &sx, &sy);
  cm.grid().worldToCell(goal.x, goal.y, &gx, &gy);
  out.status = checkEndpoints(cm, sx, sy, gx, gy);
  if (out.status != PlanStatus::kOk) return out;
  if (!search(cm, sx, sy, gx, gy, &out)) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  const Traversability traversable(cm, sx, sy, params_.start_escape_m);
  std::vector<std::pair<double, double>> pts = cellWaypoints(cm, out.cells, start, goal);
  if (params_.smooth && pts.size() > 2) pts = shortcut(cm, pts, traversable);
  std::vector<std::pair<double, double>> dense = resample(pts, params_.ds_m);
  refinePath(cm, params_, &dense, traversable);
  out.path = toPath(dense, params_.ds_m, goal.yaw);
  out.status = PlanStatus::kOk;
  return out;
}

}  // namespace carbench::planning

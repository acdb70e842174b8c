#include "planning/dwa.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::planning {
namespace {

void linspace(double lo, double hi, int n, std::vector<double>* out) {
  out->clear();
  if (n <= 1 || hi - lo < 1e-9) {
    out->push_back(n <= 1 ? hi : 0.5 * (lo + hi));
    return;
  }
  for (int i = 0; i < n; ++i) out->push_back(lo + (hi - lo) * i / (n - 1));
}

double approach(double x, double target, double step) {
  return x < target ? std::min(target, x + step) : std::max(target, x - step);
}

}  // namespace

std::size_t nearestPathIndex(const core::Path& path, double x, double y, std::size_t hint) {
  const std::size_t n = path.points.size();
  if (n == 0) return 0;
  hint = std::min(hint, n - 1);
  const std::size_t lo = hint > 20 ? hint - 20 : 0, hi = std::min(n - 1, hint + 200);
  std::size_t best = hint;
  double best_d = 1e300;
  for (std::size_t i = lo; i <= hi; ++i) {
    const double d = std::hypot(path.points[i].x - x, path.points[i].y - y);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::size_t pathIndexAhead(const core::Path& path, std::size_t from, double distance_m) {
  const auto& pts = path.points;
  std::size_t i = from;
  while (i + 1 < pts.size() && pts[i].s < pts[from].s + distance_m) ++i;
  return i;
}

double maxCurvatureAhead(const core::Path& path, std::size_t from, double distance_m) {
  const double s0 = path.points[from].s;
  double kappa = 0;
  for (std::size_t i = from; i < path.points.size() && path.points[i].s - s0 <= distance_m; ++i) {
    kappa = std::max(kappa, std::abs(path.points[i].kappa));
  }
  return kappa;
}

void DwaPlanner::sampleVelocities(double cmd_v, double cmd_omega, double kappa, double max_v,
                                  std::vector<std::pair<double, double>>* out) const {
  const auto& p = params_;
  const double vmax = std::min(p.max_v_mps, max_v);
  const double dw_v = p.acc_v_mps2 * p.window_s, dw_w = p.acc_omega_radps2 * p.window_s;
  double vlo = std::max(p.min_v_mps, cmd_v - dw_v), vhi = std::min(vmax, cmd_v + dw_v);
  const bool fan = p.sampling == DwaSampling::kFan;
  if (fan) {
    vlo = std::max(vlo, cmd_v - p.fan_dv_mps);
    vhi = std::min(vhi, cmd_v + p.fan_dv_mps);
  }
  if (vlo > vhi) vlo = vhi = std::clamp(cmd_v - dw_v, std::min(p.min_v_mps, vmax), vmax);
  const double wlo = std::max(-p.max_omega_radps, cmd_omega - dw_w), whi = std::min(p.max_omega_radps, cmd_omega + dw_w);
  std::vector<double> vs, ws;
  linspace(vlo, vhi, p.v_samples, &vs);
  out->clear();
  if (!fan) {
    linspace(std::min(wlo, whi), std::max(wlo, whi), p.omega_samples, &ws);
    for (double v : vs) {
      for (double w : ws) out->emplace_back(v, w);
    }
    return;
  }
  const double kc = cmd_omega / std::max(std::abs(cmd_v), 0.1) * (cmd_v < 0 ? -1.0 : 1.0);
  const int n = p.omega_samples, half_n = std::max(1, n / 2);
  for (double v : vs) {
    const double vk = std::max(std::abs(v), 0.05);  // a little turning even when (nearly) stopped
    const double reach = vk * p.horizon_s;
    const double dk = std::min(p.fan_kappa_min + p.fan_kappa_gain * std::abs(kappa), 2.0 * p.fan_lateral_spread_m / (reach * reach));
    for (int k = (n > 1 ? -half_n : 0); k < (n > 1 ? n - half_n : 1); ++k) {
      const double w = (v < 0 ? -vk : vk) * (kc + dk * k / half_n);
      out->emplace_back(v, std::clamp(w, std::min(wlo, whi), std::max(wlo, whi)));
    }
  }
  // Turning on the spot, which curvature samples cannot do: four extra samples when the fan
  // reaches standstill.
  if (vlo <= 0.05) {
    for (double f : {-1.0, -0.5, 0.5, 1.0}) out->emplace_back(0.0, std::clamp(f * dw_w, std::min(wlo, whi), std::max(wlo, whi)));
  }
}

bool DwaPlanner::rollout(const Costmap& cm, const core::Pose2& pose, double v0, double w0, double v, double w,
                         double* min_clearance, core::Pose2* end, const DwaRolloutOptions& options) const {
  const auto& p = params_;
  const double margin = options.margin >= 0 ? options.margin : footprint_.safety_margin_m;
  const FootprintParams bare = footprint_.bare();
  // Covering circles for a cheap clearance score (exact checks decide admissibility).
  const bool circle = footprint_.circle();
  const double hl = footprint_.length_m / 2, hw = footprint_.width_m / 2;
  const double rc = circle ? footprint_.radius_m : std::hypot(hw, hl / 3);
  const double cover[3] = {-2 * hl / 3, 0.0, 2 * hl / 3};
  const double outer = circle ? footprint_.radius_m : std::hypot(hl + std::abs(footprint_.offset_x_m), hw);
  double x = pose.x, y = pose.y, th = pose.yaw, vc = v0, wc = w0;
  double clear = 1e9;
  const int steps = static_cast<int>(std::lround(p.horizon_s / p.sim_dt_s));  // >= 1: sim_dt_s <= horizon_s
  const double dt = p.horizon_s / steps;
  auto collides = [&](double px, double py, double pth, bool score) {
    const double dc = cm.distanceAt(px + std::cos(pth) * (circle ? 0 : footprint_.offset_x_m),
                                    py + std::sin(pth) * (circle ? 0 : footprint_.offset_x_m));
    if (dc - outer - cm.resolution() < margin) {
      if (footprintClearance(cm, bare, {px, py, pth}, margin + 1e-6) < margin) return true;
    }
    if (score) {
      double c = circle ? dc - footprint_.radius_m : 1e9;
      if (!circle) {
        for (double o : cover) {
          const double ox = o + footprint_.offset_x_m;
          c = std::min(c, cm.distanceAt(px + std::cos(pth) * ox, py + std::sin(pth) * ox) - rc);
        }
      }
      clear = std::min(clear, c);
    }
    return false;
  };
  const core::Path* track = options.track;
  std::size_t hint = options.track_hint;
  for (int k = 0; k < steps; ++k) {
    vc = approach(vc, v, p.acc_v_mps2 * dt);
    if (track != nullptr) {
      // Pure pursuit onto the path: curvature 2 sin(alpha) / L to the point track_lookahead_m ahead.
      const auto& pts = track->points;
      hint = nearestPathIndex(*track, x, y, hint);
      const std::size_t la = pathIndexAhead(*track, hint, p.track_lookahead_m);
      const double dx = pts[la].x - x, dy = pts[la].y - y, L = std::max(1e-3, std::hypot(dx, dy));
      const double alpha = core::angleDiff(std::atan2(dy, dx), th);
      const double speed = std::max(std::abs(vc), std::abs(v));
      w = std::clamp(speed * 2.0 * std::sin(alpha) / L, -p.max_omega_radps, p.max_omega_radps);
      if (k == 0 && options.first_w != nullptr) *options.first_w = w;
    }
    wc = approach(wc, w, p.acc_omega_radps2 * dt);
    const double thm = th + 0.5 * wc * dt;
    x += vc * std::cos(thm) * dt;
    y += vc * std::sin(thm) * dt;
    th += wc * dt;
    if (collides(x, y, th, true)) return false;
  }
  *end = {x, y, core::wrapAngle(th)};
  *min_clearance = clear;
  // Braking tail: the sample is admissible only if the car can also stop after it.
  double tx = x, ty = y, tth = th, tv = vc, tw = wc;
  for (int k = 0; k < 100 && (std::abs(tv) > 1e-3 || std::abs(tw) > 1e-3); ++k) {
    tv = approach(tv, 0.0, p.acc_v_mps2 * dt);
    tw = approach(tw, 0.0, p.acc_omega_radps2 * dt);
    const double thm = tth + 0.5 * tw * dt;
    tx += tv * std::cos(thm) * dt;
    ty += tv * std::sin(thm) * dt;
    tth += tw * dt;
    if (collides(tx, ty, tth, false)) return false;
  }
  return true;
}

DwaResult DwaPlanner::compute(const Costmap& cm, const core::Path& path, std::size_t* path_hint, const core::Pose2& pose,
                              double v, double omega, double cmd_v, double cmd_omega, double max_v,
                              std::vector<DwaSample>* samples) const {
  DwaResult result;
  if (path.points.empty()) return result;
  const std::size_t idx = nearestPathIndex(path, pose.x, pose.y, *path_hint);
  *path_hint = idx;
  result.path_progress_s = path.points[idx].s;
  const double kappa = maxCurvatureAhead(path, idx, params_.fan_lookahead_m);
  result.margin_m = cycleMargin(cm, pose);
  const double reach = std::max(1e-3, std::min(params_.max_v_mps, max_v) * params_.horizon_s);
  const Cycle cycle{&cm, &path, idx, pose, v, omega, cmd_v, cmd_omega, reach, result.margin_m};
  std::vector<std::pair<double, double>> grid;
  for (int attempt = 0; attempt < 2 && !result.ok; ++attempt) {
    std::size_t n_arcs = 0;
    sampleGrid(attempt, cmd_v, cmd_omega, kappa, max_v, &grid, &n_arcs);
    for (std::size_t gi = 0; gi < grid.size(); ++gi) {
      const DwaSample s = evaluate(cycle, grid[gi].first, grid[gi].second, gi >= n_arcs);
      ++result.evaluated;
      if (s.admissible) {
        ++result.admissible;
        if (!result.ok || s.cost < result.best.cost) {
          result.ok = true;
          result.best = s;
        }
      }
      if (samples != nullptr) samples->push_back(s);
    }
  }
  if (result.ok) {
    result.v = result.best.v;
    result.omega = result.best.omega;
  }
  return result;
}

double DwaPlanner::cycleMargin(const Costmap& cm, const core::Pose2& pose) const {
  // Already inside the margin: this cycle's margin is the present clearance.
  const double margin = footprint_.safety_margin_m;
  const double now = footprintClearance(cm, footprint_.bare(), pose, margin + 1e-6);
  return now >= margin ? margin : std::clamp(now - 1e-3, 0.0, margin);
}

void DwaPlanner::sampleGrid(int attempt, double cmd_v, double cmd_omega, double path_kappa, double max_v,
                            std::vector<std::pair<double, double>>* grid, std::size_t* n_arcs) const {
  if (attempt == 0) {
    sampleVelocities(cmd_v, cmd_omega, path_kappa, max_v, grid);
  } else {
    // Nothing admissible in the window: widen to everything the limits allow.
    DwaParams wide = params_;
    wide.sampling = DwaSampling::kRectangle;
    wide.window_s = 1e3;
    DwaPlanner(wide, footprint_).sampleVelocities(cmd_v, cmd_omega, path_kappa, max_v, grid);
  }
  *n_arcs = grid->size();
  if (!params_.path_samples) return;
  // One path-tracking rollout per distinct moving speed of the grid.
  std::vector<double> speeds;
  for (const auto& g : *grid) {
    if (std::abs(g.first) > 0.02 && (speeds.empty() || std::abs(speeds.back() - g.first) > 1e-9)) speeds.push_back(g.first);
  }
  for (double sv : speeds) grid->emplace_back(sv, 0.0);
}

DwaSample DwaPlanner::evaluate(const Cycle& cycle, double v, double w, bool tracking) const {
  DwaSample s;
  s.v = v;
  s.omega = w;
  s.tracking = tracking;
  DwaRolloutOptions options;
  options.margin = cycle.margin;
  if (tracking) {
    options.track = cycle.path;
    options.track_hint = cycle.index;
    options.first_w = &s.omega;
  }
  s.admissible = rollout(*cycle.costmap, cycle.pose, cycle.v, cycle.omega, v, w, &s.min_clearance, &s.end, options);
  if (s.admissible) s.cost = cost(cycle, s, w);
  return s;
}

double DwaPlanner::cost(const Cycle& cycle, const DwaSample& s, double w) const {
  const auto& p = params_;
  const core::Path& path = *cycle.path;
  const std::size_t e = nearestPathIndex(path, s.end.x, s.end.y, cycle.index);
  const auto& pe = path.points[e];
  const double dist = std::hypot(s.end.x - pe.x, s.end.y - pe.y);
  const double progress = std::clamp((pe.s - path.points[cycle.index].s) / cycle.reach, -1.0, 1.0);
  double heading = 0;
  const auto& goal = path.points.back();
  const double to_goal = std::hypot(goal.x - s.end.x, goal.y - s.end.y);
  if (to_goal > 0.1) {
    const auto& pl = path.points[pathIndexAhead(path, e, p.lookahead_m)];
    const double dir = std::hypot(pl.x - s.end.x, pl.y - s.end.y) > 1e-6 ? std::atan2(pl.y - s.end.y, pl.x - s.end.x) : pl.yaw;
    heading = std::abs(core::angleDiff(dir, s.end.yaw)) / core::kPi;
  }
  const double obstacle = std::max(0.0, 1.0 - s.min_clearance / p.clearance_ref_m);
  const double vel = (p.max_v_mps - s.v) / p.max_v_mps;
  const double smooth = std::abs(s.v - cycle.cmd_v) / p.max_v_mps + std::abs(s.omega - cycle.cmd_omega) / p.max_omega_radps;
  double c = p.w_obstacle * obstacle + p.w_path * dist + p.w_progress * (1.0 - progress) + p.w_heading * heading +
             p.w_velocity * vel + p.w_smoothness * smooth;
  // Standing still makes no progress; choose it only when everything else is much worse.
  if (std::abs(s.v) < 0.02 && std::abs(w) < 0.05) c += p.w_progress;
  return c;
}

}  // namespace carbench::planning

#include "planning/navigator.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/angles.h"

namespace carbench::planning {

const char* navOutcomeName(NavOutcome o) {
  switch (o) {
    case NavOutcome::kNone: return "";
    case NavOutcome::kSuccess: return "success";
    case NavOutcome::kCollision: return "collision";
    case NavOutcome::kTimeout: return "timeout";
    case NavOutcome::kStuck: return "stuck";
    case NavOutcome::kNoPath: return "no_path";
  }
  return "";
}

double barnScore(bool success, double time_s, double reference_length_m, double floor_ot) {
  if (!success) return 0.0;
  const double ot = reference_length_m / 2.0;
  if (ot <= 0.0) return 0.0;
  return ot / std::clamp(time_s, floor_ot * ot, 8.0 * ot);
}

Navigator::Navigator(const NavigatorParams& params, const core::OccupancyGrid& static_map, const core::Pose2& start,
                     const core::Pose2& goal, const core::Pose2& laser_mount)
    : params_(params), goal_(goal), laser_mount_(laser_mount), global_(params.global), dwa_(params.dwa, params.footprint) {
  // How far a point lies outside the static map's bounds.
  auto outside = [&static_map](const core::Pose2& p) {
    const double x0 = static_map.origin.x, y0 = static_map.origin.y;
    const double x1 = x0 + static_map.width * static_map.resolution, y1 = y0 + static_map.height * static_map.resolution;
    return std::hypot(std::max({x0 - p.x, p.x - x1, 0.0}), std::max({y0 - p.y, p.y - y1, 0.0}));
  };
  const bool too_far = outside(start) > params.max_map_growth_m || outside(goal) > params.max_map_growth_m;
  core::OccupancyGrid grid = resampleAndExtend(static_map, params.costmap.resolution_m,
                                               too_far ? std::vector<core::Pose2>{} : std::vector<core::Pose2>{start, goal},
                                               params.map_margin_m);
  if (!params.use_static_map) {
    // No prior map: the map's extent only; obstacles come from the lidar and are remembered.
    std::fill(grid.data.begin(), grid.data.end(), core::OccupancyGrid::kFree);
  }
  costmap_ = std::make_unique<Costmap>(grid, params.footprint.inscribedRadius(), params.costmap);
  if (too_far) {
    outcome_ = NavOutcome::kNoPath;
    reason_ = fmt::format("the start or the goal ({:.2f}, {:.2f}) is more than max_map_growth_m = {} m outside the map", goal.x,
                          goal.y, params.max_map_growth_m);
    return;
  }
  const PlanResult r = global_.plan(*costmap_, start, goal);
  last_plan_t_ = -1e9;
  if (!r.ok()) {
    outcome_ = NavOutcome::kNoPath;
    reason_ = fmt::format("no path from ({:.2f}, {:.2f}) to the goal ({:.2f}, {:.2f}): {}", start.x, start.y, goal.x,
                          goal.y, planStatusName(r.status));
    return;
  }
  path_ = r.path;
  initial_path_ = r.path;
}

void Navigator::onScan(const core::LaserScan& scan) { pending_scan_ = scan; }

core::Pose2 Navigator::poseAt(double t) const {
  if (history_.empty()) return {};
  if (t <= history_.front().first) return history_.front().second;
  if (t >= history_.back().first) return history_.back().second;
  auto it = std::lower_bound(history_.begin(), history_.end(), t, [](const auto& a, double v) { return a.first < v; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double u = (t - a.first) / std::max(1e-9, b.first - a.first);
  return {a.second.x + u * (b.second.x - a.second.x), a.second.y + u * (b.second.y - a.second.y),
          core::wrapAngle(a.second.yaw + u * core::angleDiff(b.second.yaw, a.second.yaw))};
}

void Navigator::integrateScan() {
  if (!pending_scan_) return;
  const core::LaserScan& scan = *pending_scan_;
  std::vector<Costmap::Ray> rays;
  rays.reserve(scan.ranges.size());
  const double range = params_.costmap.obstacle_range_m;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    double r = scan.ranges[i];
    if (std::isnan(r) || r < scan.range_min) continue;  // no return, or too close to trust
    const bool hit = std::isfinite(r) && r <= range;
    if (!hit) r = range;  // nothing within range: the beam clears up to it
    const core::Pose2 laser = poseAt(scan.stamp + static_cast<double>(i) * scan.time_increment).compose(laser_mount_);
    const double a = laser.yaw + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    rays.push_back({laser.x, laser.y, laser.x + r * std::cos(a), laser.y + r * std::sin(a), hit});
  }
  costmap_->updateRays(rays);
  pending_scan_.reset();
}

bool Navigator::replan(const core::Pose2& from, double t) {
  last_plan_t_ = t;
  ++debug_.replans;
  const PlanResult r = global_.plan(*costmap_, from, goal_);
  if (!r.ok()) {
    ++debug_.failed_replans;
    if (plan_fail_since_ < 0) plan_fail_since_ = t;
    if (t - plan_fail_since_ >= params_.no_path_timeout_s) {
      outcome_ = NavOutcome::kNoPath;
      reason_ = fmt::format("replanning failed for {:.1f} s: {}", t - plan_fail_since_, planStatusName(r.status));
    }
    return false;
  }
  plan_fail_since_ = -1.0;
  path_ = r.path;
  hint_ = 0;
  return true;
}

bool Navigator::footprintFree(const core::Pose2& pose) const {
  return footprintClearance(*costmap_, params_.footprint.bare(), pose, params_.footprint.safety_margin_m + 1e-6) >=
         params_.footprint.safety_margin_m * 0.5;
}

double Navigator::headingErrorToPath(const core::Pose2& pose) const {
  if (path_.points.empty()) return 0.0;  // never without a path: the navigator has given up then
  const std::size_t la = pathIndexAhead(path_, hint_, 0.5);
  return core::angleDiff(std::atan2(path_.points[la].y - pose.y, path_.points[la].x - pose.x), pose.yaw);
}

core::Pose2 Navigator::behind(const core::Pose2& pose) const {
  const double back = params_.recovery.backup_distance_m;
  return {pose.x - back * std::cos(pose.yaw), pose.y - back * std::sin(pose.yaw), pose.yaw};
}

bool Navigator::checkProgress(double t, const core::Pose2& pose, double to_goal) {
  const auto& pc = params_.progress_checker;
  if (anchor_t_ < 0 || std::hypot(pose.x - anchor_.x, pose.y - anchor_.y) >= pc.required_movement_m) {
    // Moving to and fro is progress for the checker, but only getting nearer the goal than at
    // the last failure ends the run of failures.
    if (to_goal < failed_at_to_goal_ - pc.required_movement_m) failures_ = 0;
    anchor_t_ = t;
    anchor_ = pose;
    return true;
  }
  if (t - anchor_t_ <= pc.time_allowance_s) return true;
  if (failures_ >= pc.max_recoveries) {
    outcome_ = NavOutcome::kStuck;
    reason_ = fmt::format("moved less than {:.2f} m in {:.1f} s at ({:.2f}, {:.2f}) after {} recoveries", pc.required_movement_m,
                          pc.time_allowance_s, pose.x, pose.y, failures_);
    return false;
  }
  ++failures_;
  ++debug_.progress_recoveries;
  failed_at_to_goal_ = to_goal;
  const auto& rp = params_.recovery;
  if (rp.clear_radius_m > 0) costmap_->clearScanWithin(pose.x, pose.y, rp.clear_radius_m);
  recovery_ = {};
  recovery_.active = true;
  recovery_.until_t = t + rp.timeout_s;
  recovery_.spin_left = rp.spin_rad;
  recovery_.last_yaw = pose.yaw;
  recovery_.sign = headingErrorToPath(pose) >= 0 ? 1.0 : -1.0;
  return true;
}

bool Navigator::progressRecovery(double t, const core::Pose2& pose, core::Twist* cmd) {
  Recovery& r = recovery_;
  const auto& rp = params_.recovery;
  if (t < r.until_t && r.spin_left > 0) {
    r.spin_left -= std::abs(core::angleDiff(pose.yaw, r.last_yaw));
    r.last_yaw = pose.yaw;
    if (r.spin_left > 0 && footprintFree({pose.x, pose.y, pose.yaw + r.sign * 0.1})) {
      debug_.mode = "spin";
      cmd->angular_z = r.sign * rp.rotate_omega_radps;
      return true;
    }
    // Spun the full turn: done. Blocked before it: back up instead.
    r.backing = r.spin_left > 0;
    r.spin_left = 0;
    r.from = pose;
  } else if (r.spin_left <= 0 && !r.backing && rp.spin_rad <= 0) {
    r.backing = true;
    r.from = pose;
  }
  if (t < r.until_t && r.backing && std::hypot(pose.x - r.from.x, pose.y - r.from.y) < rp.backup_distance_m) {
    if (footprintFree(behind(pose))) {
      debug_.mode = "recover_backup";
      cmd->linear_x = rp.backup_v_mps;
      return true;
    }
  }
  // Done: a new progress window, and a fresh plan on what the robot sees now.
  r = {};
  anchor_t_ = t;
  anchor_ = pose;
  last_plan_t_ = -1e9;
  return false;
}

void Navigator::localRecovery(const core::Pose2& pose, core::Twist* cmd) {
  ++debug_.recoveries;
  const double err = headingErrorToPath(pose);
  const double sign = err >= 0 ? 1.0 : -1.0;
  bool can_turn = true;
  for (int k = 1; k <= 4 && can_turn; ++k) can_turn = footprintFree({pose.x, pose.y, pose.yaw + sign * 0.1 * k});
  if (can_turn && std::abs(err) > 0.1) {
    debug_.mode = "rotate";
    cmd->angular_z = sign * params_.recovery.rotate_omega_radps;
    return;
  }
  if (footprintFree(behind(pose))) {
    debug_.mode = "backup";
    cmd->linear_x = params_.recovery.backup_v_mps;
    return;
  }
  if (can_turn) {
    debug_.mode = "rotate";
    cmd->angular_z = sign * params_.recovery.rotate_omega_radps;
    return;
  }
  debug_.mode = "stop";
}

core::Twist Navigator::compute(double t, const core::Odometry& est, double cmd_v, double cmd_omega) {
  core::Twist cmd{t, 0.0, 0.0};
  history_.emplace_back(t, est.pose);
  while (history_.size() > 2 && history_.front().first < t - 2.0) history_.pop_front();
  integrateScan();
  if (outcome_ != NavOutcome::kNone) {
    debug_.mode = "done";
    return cmd;
  }
  const core::Pose2& pose = est.pose;
  const auto& gc = params_.goal_checker;
  const double to_goal = std::hypot(goal_.x - pose.x, goal_.y - pose.y);
  if (to_goal <= 0.5 * gc.xy_tolerance_m) {
    const double yaw_err = core::angleDiff(goal_.yaw, pose.yaw);
    if (gc.yaw_tolerance_rad >= core::kPi || std::abs(yaw_err) <= gc.yaw_tolerance_rad) {
      outcome_ = NavOutcome::kSuccess;
      debug_.mode = "done";
      return cmd;
    }
    debug_.mode = "goal_yaw";
    cmd.angular_z = std::clamp(2.0 * yaw_err, -params_.recovery.rotate_omega_radps, params_.recovery.rotate_omega_radps);
    anchor_t_ = t;  // turning on the spot at the goal is progress
    return cmd;
  }
  if (!recovery_.active && !checkProgress(t, pose, to_goal)) return cmd;
  if (recovery_.active && progressRecovery(t, pose, &cmd)) return cmd;
  // Replanning: periodically, and at once when the path ahead is blocked.
  if (t - last_plan_t_ >= params_.replan_period_s ||
      pathBlocked(*costmap_, path_, nearestPathIndex(path_, pose.x, pose.y, hint_), params_.blocked_horizon_m)) {
    if (t - last_plan_t_ >= std::min(0.2, params_.replan_period_s)) replan(pose, t);
    if (outcome_ != NavOutcome::kNone) return cmd;
  }
  // Slow down so the car can stop at the goal.
  const double max_v = std::sqrt(2.0 * params_.dwa.acc_v_mps2 * std::max(0.0, to_goal - 0.25 * gc.xy_tolerance_m)) + 0.05;
  debug_.dwa = dwa_.compute(*costmap_, path_, &hint_, pose, est.linear_x, est.angular_z, cmd_v, cmd_omega, max_v);
  if (debug_.dwa.ok) {
    debug_.mode = "dwa";
    cmd.linear_x = debug_.dwa.v;
    cmd.angular_z = debug_.dwa.omega;
    return cmd;
  }
  localRecovery(pose, &cmd);
  return cmd;
}

}  // namespace carbench::planning

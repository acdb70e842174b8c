#include "control/regulated_pure_pursuit.h"

#include <algorithm>
#include <cmath>

#include "core/path_geometry.h"

namespace carbench::control {

RegulatedPurePursuit::RegulatedPurePursuit(const RegulatedPurePursuitParams& params)
    : PathTracker(params.tracking), params_(params) {}

core::Pose2 RegulatedPurePursuit::goalPoint(const TrackingState& st, double l) const {
  const core::Path& p = path();
  const auto& pts = p.points;
  auto rel = [&st](double x, double y, double yaw) { return core::Pose2{x - st.pose.x, y - st.pose.y, yaw}; };
  // Start at the projection (inside the circle unless the car is more than L off the path).
  core::Pose2 a = rel(st.projection.x, st.projection.y, st.projection.yaw);
  for (std::size_t i = st.projection.segment + 1; i < pts.size(); ++i) {
    const core::Pose2 b = rel(pts[i].x, pts[i].y, pts[i].yaw);
    if (std::hypot(b.x, b.y) >= l) {
      const core::Pose2 g = std::hypot(a.x, a.y) <= l ? circleSegmentExit(a, b, l) : b;
      return {g.x + st.pose.x, g.y + st.pose.y, g.yaw};
    }
    a = b;
  }
  // The whole rest of the path is inside the circle: continue along the final heading.
  const auto& e = pts.back();
  const core::Pose2 last = rel(e.x, e.y, e.yaw);
  const core::Pose2 far{last.x + 2.0 * l * std::cos(e.yaw), last.y + 2.0 * l * std::sin(e.yaw), e.yaw};
  const core::Pose2 g = std::hypot(last.x, last.y) <= l ? circleSegmentExit(last, far, l) : last;
  return {g.x + st.pose.x, g.y + st.pose.y, g.yaw};
}

double RegulatedPurePursuit::regulateSpeed(const TrackingState& st, double v) {
  lookahead_ = params_.use_velocity_scaled_lookahead
                   ? timeScaledLookahead(st.input->v, params_.lookahead_time_s, params_.min_lookahead_m, params_.max_lookahead_m)
                   : params_.lookahead_m;
  goal_ = goalPoint(st, lookahead_);
  const core::Pose2 rel = st.pose.between(goal_);
  kappa_ = purePursuitCurvature(rel.x, rel.y);
  if (params_.use_regulated_linear_velocity_scaling) {
    v = curvatureRegulatedSpeed(v, kappa_, params_.regulated_min_radius_m, params_.regulated_min_speed_mps);
  }
  const double remaining = path().length() - st.projection.s;
  return approachScaledSpeed(v, remaining, params_.approach_scaling_dist_m, params_.approach_min_speed_mps);
}

double RegulatedPurePursuit::steer(const TrackingState& st) {
  debug_.lookahead = goal_;
  return st.v * kappa_;
}

}  // namespace carbench::control

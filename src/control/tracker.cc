#include "control/tracker.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::control {

PathTracker::PathTracker(const TrackingParams& params)
    : tracking_(params), yaw_rate_filter_(params.yaw_rate_cutoff_hz) {}

void PathTracker::reset() {
  progress_ = {};
  have_progress_ = false;
  finished_ = path_.points.size() < 2;
  yaw_rate_filter_.reset();
  sent_.clear();
  debug_ = {};
  resetLaw();
}

void PathTracker::setPath(const core::Path& path) {
  path_ = path;
  reset();
}

core::PathProjection PathTracker::project(const core::Pose2& pose) const {
  // Before the first tick the window starts at segment 0 (back 0): a path starts where the car is.
  const std::size_t hint = have_progress_ ? progress_.segment : 0;
  const std::size_t back = have_progress_ ? static_cast<std::size_t>(tracking_.search_back) : 0;
  return core::projectOntoPath(path_, pose.x, pose.y, hint, back, static_cast<std::size_t>(tracking_.search_ahead));
}

core::Pose2 PathTracker::predictFromHistory(const core::Pose2& pose, double now) const {
  // A command published at t_k acts from t_k + delay until the next one acts. The estimate at
  // `now` already contains everything that acted before `now`; what acts in [now, now + delay)
  // are the commands published in [now - delay, now), preceded by the last one before that.
  const double d = tracking_.delay_s;
  core::Pose2 p = pose;
  double t = now;
  VelocityCommand active{};  // before the first command the car stood still
  std::size_t k = 0;
  while (k < sent_.size() && sent_[k].stamp + d <= now) active = sent_[k++].cmd;
  while (t < now + d) {
    const double next = k < sent_.size() ? std::min(sent_[k].stamp + d, now + d) : now + d;
    p = predictPose(p, active.v, active.omega, next - t);
    t = next;
    if (k < sent_.size()) active = sent_[k++].cmd;
  }
  return p;
}

double PathTracker::curvatureAhead(const TrackingState& st, double preview_s) const {
  if (preview_s <= 0.0) return st.projection.kappa;
  return core::interpolateAtS(path_, st.projection.s + std::abs(st.v) * preview_s, st.projection.segment).kappa;
}

bool PathTracker::updateProgress(const ControllerInput& in) {
  progress_ = project(in.pose);
  have_progress_ = true;
  debug_ = {};
  debug_.lateral_error = progress_.lateral;
  const auto& end = path_.points.back();
  const double length = path_.length();
  const double to_end = std::hypot(in.pose.x - end.x, in.pose.y - end.y);
  const bool near_end = to_end <= tracking_.goal_tolerance_m && length - progress_.s <= 2.0 * tracking_.goal_tolerance_m;
  // The projection clamps at the last point once the car is level with or beyond it (this also
  // covers a path whose last segment has zero length).
  const bool past_end = progress_.s >= length - 1e-9;
  return near_end || past_end;
}

void PathTracker::compensateDelay(const ControllerInput& in, double yaw_rate, TrackingState* st) {
  st->pose = in.pose;
  st->projection = progress_;
  if (tracking_.delay_compensation && tracking_.delay_s > 0.0) {
    if (tracking_.predict_with == PredictWith::kHistory) {
      st->pose = predictFromHistory(in.pose, in.stamp);
    } else {
      const double v_pred = tracking_.predict_with == PredictWith::kEstimate ? in.v : in.last_cmd_v;
      st->pose = predictPose(in.pose, v_pred, yaw_rate, tracking_.delay_s);
    }
    st->projection = project(st->pose);
    debug_.predicted = st->pose;
  }
  st->e = -st->projection.lateral;
  st->heading_error = core::angleDiff(st->projection.yaw, st->pose.yaw);
}

double PathTracker::speedCommand(TrackingState* st) {
  const core::PathPoint ref = core::interpolateAtS(path_, st->projection.s, st->projection.segment);
  st->v_ref = std::abs(ref.v);
  double v = st->v_ref;
  if (tracking_.end_decel_mps2 > 0.0) {
    // Arrive at the goal tolerance at min_speed_mps, so the final step to zero is small.
    const double remaining = std::max(0.0, path_.length() - st->projection.s - tracking_.goal_tolerance_m);
    const double v_min = tracking_.min_speed_mps;
    v = std::min(v, std::sqrt(v_min * v_min + 2.0 * tracking_.end_decel_mps2 * remaining));
  }
  v = regulateSpeed(*st, v);
  v = std::max(v, tracking_.min_speed_mps);
  return limitLinear(v, st->input->last_cmd_v, st->dt, tracking_.limits);
}

core::Twist PathTracker::compute(const ControllerInput& in, double dt) {
  core::Twist out;
  out.stamp = in.stamp;
  if (finished_) return out;
  // 1.-2. Progress, from the estimated pose, and the end of the path.
  if (updateProgress(in)) {
    finished_ = true;
    return out;
  }
  // 3. Delay compensation. The filter runs every tick so it is settled when it is needed.
  const double yaw_rate = yaw_rate_filter_.update(in.omega, dt);
  TrackingState st;
  st.input = &in;
  st.dt = dt;
  compensateDelay(in, yaw_rate, &st);
  // 4. Speed.
  st.v = speedCommand(&st);
  // 5. Steering.
  debug_.lookahead = core::Pose2{st.projection.x, st.projection.y, st.projection.yaw};
  const double omega = steer(st);
  // 6. Limits.
  const VelocityCommand cmd = applyLimits({st.v, omega}, {in.last_cmd_v, in.last_cmd_omega}, dt, tracking_.limits);
  out.linear_x = cmd.v;
  out.angular_z = cmd.omega;
  if (keepsHistory()) sent_.push(in.stamp, cmd, tracking_.delay_s);
  return out;
}

}  // namespace carbench::control

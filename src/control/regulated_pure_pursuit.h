// Regulated pure pursuit (registry name "regulated_pure_pursuit"), after Nav2's controller of
// that name, written from its documentation: pure pursuit whose lookahead grows with speed
// (L = |v| * lookahead_time_s in [min_lookahead_m, max_lookahead_m], with v the estimated speed
// as in Nav2), whose goal point is where a circle of radius L about the (predicted) car leaves
// the path (interpolated between path samples; beyond the last point the path continues along
// its final heading), and whose speed is regulated:
//   curvature   on an arc tighter than regulated_min_radius_m the speed is scaled by
//               radius / regulated_min_radius_m, not below regulated_min_speed_mps
//               (curvatureRegulatedSpeed), the radius being that of the pure-pursuit arc;
//   approach    within approach_scaling_dist_m of the end the speed is scaled by the remaining
//               distance / approach_scaling_dist_m, not below approach_min_speed_mps.
// Then omega = v * kappa_pp. Nav2's obstacle-cost regulation, rotate-to-heading and reversing
// have no counterpart here (the path follower has no costmap and drives forwards). Shared steps
// (progress, delay compensation, limits) as in tracker.h; delay compensation is on by default,
// as for pure pursuit.
#pragma once

#include "control/control_laws.h"
#include "control/tracker.h"

namespace carbench::control {

struct RegulatedPurePursuitParams {
  double lookahead_time_s = 0.75;
  double min_lookahead_m = 0.15;
  double max_lookahead_m = 0.9;
  bool use_velocity_scaled_lookahead = true;
  double lookahead_m = 0.3;
  bool use_regulated_linear_velocity_scaling = true;
  double regulated_min_radius_m = 0.9;
  double regulated_min_speed_mps = 0.25;
  double approach_scaling_dist_m = 0.6;
  double approach_min_speed_mps = 0.05;
  TrackingParams tracking;

  RegulatedPurePursuitParams() { tracking.delay_compensation = true; }

  template <class V>
  void visit(V& v) {
    v.num("lookahead_time_s", lookahead_time_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "velocity-scaled lookahead: L = estimated speed * lookahead_time_s (Nav2 lookahead_time; Nav2's 1.5 s suits 0.5 m/s service robots, 0.75 s this car)"});
    v.num("min_lookahead_m", min_lookahead_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "smallest velocity-scaled lookahead (Nav2 min_lookahead_dist)"});
    v.num("max_lookahead_m", max_lookahead_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "largest velocity-scaled lookahead (Nav2 max_lookahead_dist)"});
    v.flag("use_velocity_scaled_lookahead", use_velocity_scaled_lookahead, "scale the lookahead with speed; false: the fixed lookahead_m");
    v.num("lookahead_m", lookahead_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "fixed lookahead when use_velocity_scaled_lookahead is false (Nav2 lookahead_dist)"});
    v.flag("use_regulated_linear_velocity_scaling", use_regulated_linear_velocity_scaling, "slow down on arcs tighter than regulated_min_radius_m");
    v.num("regulated_min_radius_m", regulated_min_radius_m, {.unit = "m", .min = 0.01, .max = 100.0, .doc = "turning radius below which the speed is scaled by radius / regulated_min_radius_m (Nav2 regulated_linear_scaling_min_radius)"});
    v.num("regulated_min_speed_mps", regulated_min_speed_mps, {.unit = "m/s", .min = 0.0, .max = 5.0, .doc = "the curvature regulation does not slow below this (Nav2 regulated_linear_scaling_min_speed)"});
    v.num("approach_scaling_dist_m", approach_scaling_dist_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "within this path distance of the end the speed is scaled by the remaining distance over it; 0 disables (Nav2 approach_velocity_scaling_dist)"});
    v.num("approach_min_speed_mps", approach_min_speed_mps, {.unit = "m/s", .min = 0.0, .max = 5.0, .doc = "the approach scaling does not slow below this (Nav2 min_approach_linear_velocity)"});
    tracking.visit(v);
  }
  void validate(const core::ParamCheck& check) const {
    check.notAbove("min_lookahead_m", min_lookahead_m, "max_lookahead_m", max_lookahead_m);
  }
};

class RegulatedPurePursuit final : public PathTracker {
 public:
  explicit RegulatedPurePursuit(const RegulatedPurePursuitParams& params = {});
  const RegulatedPurePursuitParams& params() const { return params_; }
  // The lookahead distance (m) and the pure-pursuit curvature (1/m) of the last tick.
  double lastLookahead() const { return lookahead_; }
  double lastCurvature() const { return kappa_; }

 protected:
  double regulateSpeed(const TrackingState& state, double v) override;
  double steer(const TrackingState& state) override;

 private:
  // The goal point at distance L from `pose`, searching forwards from the projection.
  core::Pose2 goalPoint(const TrackingState& state, double l) const;

  RegulatedPurePursuitParams params_;
  core::Pose2 goal_;
  double lookahead_ = 0.0;
  double kappa_ = 0.0;
};

}  // namespace carbench::control

// What every path-tracking controller shares: progress along the path, delay compensation,
// the speed command, the end-of-path test and the limiter. A concrete controller supplies only
// its steering law (the yaw rate) through PathTracker::steer().
//
// One control tick (PathTracker::compute):
//  1. Progress: project the estimated pose onto the path's segments with a window of
//     `search_back` / `search_ahead` segments around the previous projection's segment, so a
//     self-crossing path (a figure eight) never jumps branches. The first tick after setPath()
//     or reset() searches from the first segment.
//  2. Finished: when the car is within `goal_tolerance_m` of the last point (and the projection
//     is within 2 * goal_tolerance_m of the end in arc length, so a closed loop does not finish
//     at its start), or the projection has reached the last point (the car is level with or
//     past the end). A path with fewer than two points is finished at once. From then on
//     the command is exactly zero (without the acceleration limit) until reset() or setPath().
//  3. Delay compensation (optional): the pose is predicted `delay_s` ahead along an arc, with
//     the previous command's (or the estimated) forward speed and the low-passed estimated
//     yaw rate (a Smith-predictor-style forward prediction), and projected again (same window).
//  4. Speed: the path's reference speed at that projection, capped by
//     sqrt(min_speed_mps^2 + 2 * end_decel_mps2 * (remaining arc length - goal_tolerance_m)) so
//     the car brakes and arrives at the goal tolerance at min_speed_mps, raised to at least
//     `min_speed_mps` (a path whose profile starts or ends at 0 m/s would otherwise never be
//     started or finished), then limited by limits.max_linear and limits.max_linear_accel.
//     A law may lower the speed before this (regulateSpeed(); regulated pure pursuit does).
//     The step from min_speed_mps to zero at the end is the only change that bypasses the
//     acceleration limit.
//  5. Steering: the concrete law computes omega from the (predicted) pose, its projection and
//     the speed of step 4.
//  6. Limits: (v, omega) passes applyLimits() relative to the previous command
//     (ControllerInput::last_cmd_v / last_cmd_omega) over dt.
// Paths are driven forwards only (reference speeds are taken as magnitudes). The prediction
// with predict_with = "history" needs ControllerInput::stamp.
//
// debug(): `lookahead` is the goal point for pure pursuit and the projection point (with the
// path heading) for the others; `predicted` is the delay-compensated pose when compensation is
// on; `lateral_error` is the signed offset of the estimated (not predicted) pose from the path,
// positive when the car is left of it (PathProjection::lateral), in metres.
#pragma once

#include <cstddef>

#include "control/command_history.h"
#include "control/control_laws.h"
#include "control/controller.h"
#include "control/limiter.h"
#include "core/params.h"
#include "core/path_geometry.h"

namespace carbench::control {

// The speed the delay compensation predicts with (TrackingParams::predict_with).
enum class PredictWith { kCommand, kEstimate, kHistory };
inline constexpr core::EnumName<PredictWith> kPredictWithNames[] = {
    {PredictWith::kCommand, "command"}, {PredictWith::kEstimate, "estimate"}, {PredictWith::kHistory, "history"}};

// The keys every controller type has, at the top level of its "controller" object.
struct TrackingParams {
  LimitParams limits;
  bool delay_compensation = false;
  double delay_s = 0.08;
  PredictWith predict_with = PredictWith::kCommand;
  double yaw_rate_cutoff_hz = 10.0;
  double goal_tolerance_m = 0.05;
  double min_speed_mps = 0.05;
  double end_decel_mps2 = 0.5;
  int search_back = 20;
  int search_ahead = 100;

  template <class V>
  void visit(V& v) {
    v.section("limits", limits);
    v.flag("delay_compensation", delay_compensation, "predict the pose delay_s ahead (Smith-predictor style) before the control law sees it");
    v.num("delay_s", delay_s, {.unit = "s", .min = 0.0, .max = 1.0, .doc = "prediction horizon of the delay compensation: the total command-to-motion delay to cover"});
    v.choice("predict_with", predict_with, kPredictWithNames,
             "prediction input: \"command\" = previous command's speed with the low-passed estimated yaw rate, \"estimate\" = estimated speed "
             "with the low-passed estimated yaw rate, \"history\" = this controller's own commands of the last delay_s (exact for a pure delay)");
    v.num("yaw_rate_cutoff_hz", yaw_rate_cutoff_hz, {.unit = "Hz", .min = 0.0, .max = 1000.0, .doc = "cutoff of the first-order low-pass on the estimated yaw rate used by the prediction; 0 = unfiltered"});
    v.num("goal_tolerance_m", goal_tolerance_m, {.unit = "m", .min = 0.001, .max = 10.0, .doc = "the path is finished when the car is this close to its last point"});
    v.num("min_speed_mps", min_speed_mps, {.unit = "m/s", .min = 0.0, .max = 5.0, .doc = "lowest speed commanded before the end is reached (paths whose profile starts or ends at 0)"});
    v.num("end_decel_mps2", end_decel_mps2, {.unit = "m/s^2", .min = 0.0, .max = 20.0, .doc = "braking towards the end: speed capped so the car reaches the goal tolerance at min_speed_mps; 0 disables"});
    v.integer("search_back", search_back, {.unit = "samples", .min = 0, .max = 1000000, .doc = "projection window: path segments searched behind the previous projection"});
    v.integer("search_ahead", search_ahead, {.unit = "samples", .min = 1, .max = 1000000, .doc = "projection window: path segments searched ahead of the previous projection"});
  }
};

// The state a steering law sees in one tick.
struct TrackingState {
  const ControllerInput* input = nullptr;
  core::Pose2 pose;                  // the pose the law acts on: predicted when compensating
  core::PathProjection projection;   // of `pose`, within the progress window
  double e = 0.0;                    // m, path offset seen from the car (= -projection.lateral)
  double heading_error = 0.0;        // rad, path yaw - car yaw
  double v_ref = 0.0;                // m/s, the path's reference speed at the projection
  double v = 0.0;                    // m/s, the forward speed commanded this tick (limited)
  double dt = 0.0;                   // s, control period
};

class PathTracker : public Controller {
 public:
  explicit PathTracker(const TrackingParams& params);

  void reset() override;
  void setPath(const core::Path& path) override;
  core::Twist compute(const ControllerInput& in, double dt) override;
  bool finished() const override { return finished_; }
  ControllerDebug debug() const override { return debug_; }

  // The projection of the estimated (not predicted) pose in the last tick: progress along the path.
  const core::PathProjection& progress() const { return progress_; }
  const TrackingParams& trackingParams() const { return tracking_; }
  const core::Path& path() const { return path_; }

 protected:
  // The yaw rate (rad/s) of the concrete law, before the limiter. May set debug_.lookahead
  // (which defaults to the projection point).
  virtual double steer(const TrackingState& state) = 0;
  // The forward speed (m/s) the law asks for, given the reference speed of step 4 after the
  // end-of-path braking (`v`). Called before min_speed_mps and the linear limits are applied,
  // with state.v still unset. The default keeps `v`; regulated pure pursuit slows on curves.
  virtual double regulateSpeed(const TrackingState& state, double v) {
    (void)state;
    return v;
  }
  // The path curvature (1/m) preview_s ahead of the projection at the commanded speed:
  // at arc length projection.s + |v| * preview_s (clamped to the path).
  double curvatureAhead(const TrackingState& state, double preview_s) const;
  // Clears the law's own state (integrators, filters).
  virtual void resetLaw() {}

  ControllerDebug debug_;

 private:
  core::PathProjection project(const core::Pose2& pose) const;
  core::Pose2 predictFromHistory(const core::Pose2& pose, double now) const;
  // Steps 1 and 2: the progress of the estimated pose; true when the path is finished.
  bool updateProgress(const ControllerInput& in);
  // Step 3: the pose the law acts on and its projection.
  void compensateDelay(const ControllerInput& in, double yaw_rate, TrackingState* st);
  // Step 4: sets state->v_ref and returns the forward speed of this tick (limited).
  double speedCommand(TrackingState* state);
  bool keepsHistory() const {
    return tracking_.delay_compensation && tracking_.predict_with == PredictWith::kHistory;
  }

  TrackingParams tracking_;
  core::Path path_;
  core::PathProjection progress_;
  bool have_progress_ = false;
  bool finished_ = true;  // no path yet
  LowPassFilter yaw_rate_filter_;
  CommandHistory sent_;  // own commands, for predict_with = "history"
};

}  // namespace carbench::control

// Pure pursuit with a speed-scaled lookahead and delay compensation (registry name
// "pure_pursuit"). Each tick (see tracker.h for the shared steps): the pose is predicted
// delay_s ahead, projected onto the path, the goal point is found by walking the lookahead
// distance L(v) along the path from that projection (beyond the last point the path is
// extended along its final heading), and the car steers on the arc through the goal:
// omega = v * 2 * y_goal / |goal|^2, goal in the (predicted) robot frame.
// With curvature_feedforward the path's curvature (read curvature_preview_s ahead at the
// commanded speed) is fed forward and pure pursuit only corrects the deviation from the path
// (purePursuitFeedForwardOmega in control_laws.h); it is off by default.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "control/control_laws.h"
#include "control/tracker.h"

namespace carbench::control {

// The "lookahead" section. Its arrays are not visited (the visitor has no arrays): the reader
// marks them as known and readPurePursuitParams() parses them, with errors naming the key.
//   "table":      [[v, L], ...]  m/s, m; at least one breakpoint, v >= 0 strictly increasing,
//                                L > 0; linear interpolation, constant beyond the ends.
//   "polynomial": [c0, c1, ...]  L = c0 + c1 |v| + c2 v^2 + ... (m, with v in m/s).
inline constexpr core::EnumName<LookaheadCurve::Mode> kLookaheadModeNames[] = {
    {LookaheadCurve::Mode::kFieldDefault, "field_default"},
    {LookaheadCurve::Mode::kTable, "table"},
    {LookaheadCurve::Mode::kPolynomial, "polynomial"},
    {LookaheadCurve::Mode::kGain, "gain"}};

struct LookaheadParams {
  LookaheadCurve::Mode mode = LookaheadCurve::Mode::kFieldDefault;
  std::vector<LookaheadBreakpoint> table;
  std::vector<double> polynomial;

  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, kLookaheadModeNames,
             "lookahead curve L(v): the field curve (0.15 m below 0.2 m/s, jumping to 0.2 m there, 0.36 m above 0.6 m/s), "
             "a [[v, L], ...] table, polynomial coefficients [c0, c1, ...], or lookahead_gain * v; "
             "always clamped to [lookahead_min_m, lookahead_max_m]");
    if constexpr (std::is_same_v<V, core::JsonReader>) {
      v.ignore("table");
      v.ignore("polynomial");
    }
  }
};

// The speed that sets the lookahead (PurePursuitParams::lookahead_speed).
enum class LookaheadSpeed { kReference, kEstimate };
inline constexpr core::EnumName<LookaheadSpeed> kLookaheadSpeedNames[] = {{LookaheadSpeed::kReference, "reference"},
                                                                         {LookaheadSpeed::kEstimate, "estimate"}};

struct PurePursuitParams {
  LookaheadParams lookahead;
  double lookahead_gain = 0.5;
  double lookahead_min_m = 0.15;
  double lookahead_max_m = 1.0;
  LookaheadSpeed lookahead_speed = LookaheadSpeed::kReference;
  bool curvature_feedforward = false;
  double feedforward_gain = 1.0;
  double curvature_preview_s = 0.0;
  TrackingParams tracking;

  // Pure pursuit compensates the delay by default; the other controllers do not.
  PurePursuitParams() { tracking.delay_compensation = true; }

  template <class V>
  void visit(V& v) {
    v.section("lookahead", lookahead);
    v.num("lookahead_gain", lookahead_gain, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "lookahead time: L = lookahead_gain * v in lookahead.mode \"gain\""});
    v.num("lookahead_min_m", lookahead_min_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "smallest lookahead distance (every mode)"});
    v.num("lookahead_max_m", lookahead_max_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "largest lookahead distance (every mode)"});
    v.choice("lookahead_speed", lookahead_speed, kLookaheadSpeedNames, "speed that sets the lookahead: the path's reference speed at the projection, or the estimated speed");
    v.flag("curvature_feedforward", curvature_feedforward, "feed the path curvature forward: omega = v * (kappa_pp + feedforward_gain * (kappa_path - kappa_pp_on_path)); off = plain pure pursuit");
    v.num("feedforward_gain", feedforward_gain, {.unit = "", .min = 0.0, .max = 2.0, .doc = "weight of the curvature feed-forward (1: a car on the path commands exactly v * kappa_path)"});
    v.num("curvature_preview_s", curvature_preview_s, {.unit = "s", .min = 0.0, .max = 2.0, .doc = "the fed-forward curvature is read this far ahead of the projection (at the commanded speed), to cover an uncompensated delay"});
    tracking.visit(v);
  }
  void validate(const core::ParamCheck& check) const;

  LookaheadCurve curve() const;
};

// Reads the pure-pursuit parameters of a controller object, including the lookahead arrays,
// and checks them together (a table when mode is "table", ...; min <= max in validate()).
PurePursuitParams readPurePursuitParams(const core::Json* object, const std::string& source, const std::string& prefix);

// The effective configuration, arrays included.
core::Json toJson(const PurePursuitParams& params);

class PurePursuit final : public PathTracker {
 public:
  explicit PurePursuit(const PurePursuitParams& params = {});
  const PurePursuitParams& params() const { return params_; }

 protected:
  double steer(const TrackingState& state) override;

 private:
  PurePursuitParams params_;
  LookaheadCurve curve_;
};

}  // namespace carbench::control

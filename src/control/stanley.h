// Stanley for a differential drive (registry name "stanley"). Evaluated at the axle centre
// (no front axle): the Stanley steering angle delta = heading_error + atan2(k * e,
// softening + |v|) becomes a desired heading change that a proportional heading loop turns
// the car through, on top of a curvature feed-forward:
//   omega = v * kappa + k_heading * delta.
// v is the speed commanded this tick, kappa the path curvature at the projection (or
// curvature_preview_s ahead of it, to cover the command delay), e and the
// heading error as in control_laws.h (positive = turn left).
#pragma once

#include "control/control_laws.h"
#include "control/tracker.h"

namespace carbench::control {

struct StanleyParams {
  double k_cross_track = 2.0;
  double softening_mps = 0.1;
  double k_heading = 3.0;
  bool curvature_feedforward = true;
  double curvature_preview_s = 0.0;
  TrackingParams tracking;

  template <class V>
  void visit(V& v) {
    v.num("k_cross_track", k_cross_track, {.unit = "1/s", .min = 0.0, .max = 100.0, .doc = "Stanley gain k in atan2(k * e, softening + v)"});
    v.num("softening_mps", softening_mps, {.unit = "m/s", .min = 0.001, .max = 10.0, .doc = "Stanley softening speed: keeps the cross-track term bounded at low speed"});
    v.num("k_heading", k_heading, {.unit = "1/s", .min = 0.01, .max = 100.0, .doc = "yaw rate per radian of Stanley steering angle"});
    v.flag("curvature_feedforward", curvature_feedforward, "add omega_ff = v * kappa of the path at the projection");
    v.num("curvature_preview_s", curvature_preview_s, {.unit = "s", .min = 0.0, .max = 2.0, .doc = "the fed-forward curvature is read this far ahead of the projection (at the commanded speed), so a turn is commanded before the delayed car reaches it; 0 = at the projection"});
    tracking.visit(v);
  }

  StanleyGains gains() const { return {k_cross_track, softening_mps, k_heading}; }
};

class Stanley final : public PathTracker {
 public:
  explicit Stanley(const StanleyParams& params = {});
  const StanleyParams& params() const { return params_; }

 protected:
  double steer(const TrackingState& state) override;

 private:
  StanleyParams params_;
};

}  // namespace carbench::control

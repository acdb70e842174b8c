// Kinematic sliding-mode path tracking (registry name "sliding_mode"), written per metre
// travelled (see slidingModeOmega() in control_laws.h for the derivation):
//   surface   s = sin(heading_error) + lambda * e      (= (de/dt + lambda * v * e) / v)
//   reaching  ds/dt = -v * (k_switch * f(s / boundary_layer) + k_reach * s)
//   law       omega = v * kappa + v * (k_switch * f + k_reach * s + lambda * sin(heading_error))
//                     / max(cos(heading_error), 0.2)
// f is tanh (default) or sat: a boundary layer instead of sign(s), so the command does not
// chatter; inside it the law is linear with gain k_switch / boundary_layer + k_reach. On the
// surface the cross-track error decays as exp(-lambda * distance travelled).
#pragma once

#include "control/control_laws.h"
#include "control/tracker.h"

namespace carbench::control {

inline constexpr core::EnumName<Switching> kSwitchingNames[] = {{Switching::kTanh, "tanh"}, {Switching::kSat, "sat"}};

struct SlidingModeParams {
  double lambda = 3.0;
  double k_switch = 1.0;
  double k_reach = 2.0;
  double boundary_layer = 0.2;
  Switching switching = Switching::kTanh;
  bool curvature_feedforward = true;
  TrackingParams tracking;

  template <class V>
  void visit(V& v) {
    v.num("lambda", lambda, {.unit = "1/m", .min = 0.001, .max = 100.0, .doc = "sliding-surface slope: on the surface the cross-track error decays as exp(-lambda * distance)"});
    v.num("k_switch", k_switch, {.unit = "1/m", .min = 0.0, .max = 100.0, .doc = "switching gain of the reaching law (robustness to bounded disturbances)"});
    v.num("k_reach", k_reach, {.unit = "1/m", .min = 0.0, .max = 100.0, .doc = "proportional gain of the reaching law"});
    v.num("boundary_layer", boundary_layer, {.unit = "", .min = 0.0, .max = 10.0, .doc = "boundary-layer width on the (dimensionless) surface; 0 = pure sign() switching (chatters)"});
    v.choice("switching", switching, kSwitchingNames, "switching function inside the boundary layer");
    v.flag("curvature_feedforward", curvature_feedforward, "add omega_ff = v * kappa of the path at the projection");
    tracking.visit(v);
  }

  SlidingModeGains gains() const {
    return {lambda, k_switch, k_reach, boundary_layer, switching};
  }
};

class SlidingMode final : public PathTracker {
 public:
  explicit SlidingMode(const SlidingModeParams& params = {});
  const SlidingModeParams& params() const { return params_; }

 protected:
  double steer(const TrackingState& state) override;

 private:
  SlidingModeParams params_;
};

}  // namespace carbench::control

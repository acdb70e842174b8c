#include "control/pid.h"

#include <algorithm>
#include <cmath>

namespace carbench::control {

Pid::Pid(const PidParams& params)
    : PathTracker(params.tracking), params_(params), rate_filter_(params.derivative_cutoff_hz, false) {}

void Pid::resetLaw() {
  integral_ = 0.0;
  previous_e_ = 0.0;
  have_previous_ = false;
  rate_filter_.reset();
}

double Pid::steer(const TrackingState& st) {
  const PidGains g = params_.gains();
  const double kappa = params_.curvature_feedforward ? st.projection.kappa : 0.0;

  double e_rate = 0.0;
  if (have_previous_ && st.dt > 0.0) e_rate = rate_filter_.update((st.e - previous_e_) / st.dt, st.dt);
  previous_e_ = st.e;
  have_previous_ = true;

  const double limit = g.ki > 0.0 ? params_.integral_max_radps / g.ki : 0.0;
  const bool in_zone = std::abs(st.e) <= params_.integral_zone_m;
  const double candidate = in_zone ? std::clamp(integral_ + st.e * std::max(st.dt, 0.0), -limit, limit) : integral_;
  const double omega = pidOmega(st.e, candidate, e_rate, st.heading_error, st.v, kappa, g);
  // Conditional integration: keep the old integral when the output saturates and the error
  // would drive it deeper into saturation.
  const double max_w = trackingParams().limits.max_angular;
  const bool winding = std::abs(omega) > max_w && st.e * omega > 0.0;
  if (!winding) {
    integral_ = candidate;
    return omega;
  }
  return pidOmega(st.e, integral_, e_rate, st.heading_error, st.v, kappa, g);
}

}  // namespace carbench::control

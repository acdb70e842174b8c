#include "control/stanley.h"

namespace carbench::control {

Stanley::Stanley(const StanleyParams& params) : PathTracker(params.tracking), params_(params) {}

double Stanley::steer(const TrackingState& st) {
  const double kappa = params_.curvature_feedforward ? curvatureAhead(st, params_.curvature_preview_s) : 0.0;
  return stanleyOmega(st.heading_error, st.e, st.v, st.v, kappa, params_.gains());
}

}  // namespace carbench::control

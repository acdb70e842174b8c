#include "control/sliding_mode.h"

namespace carbench::control {

SlidingMode::SlidingMode(const SlidingModeParams& params) : PathTracker(params.tracking), params_(params) {}

double SlidingMode::steer(const TrackingState& st) {
  const double kappa = params_.curvature_feedforward ? st.projection.kappa : 0.0;
  return slidingModeOmega(st.e, st.heading_error, st.v, kappa, params_.gains());
}

}  // namespace carbench::control

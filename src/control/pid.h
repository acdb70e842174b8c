// PID on the cross-track error (registry name "pid"):
//   omega = v * kappa_ref + kp * e + ki * integral(e) + kd * de/dt + k_yaw * heading_error,
// with e and the heading error as in control_laws.h (positive = turn left), kappa_ref the path
// curvature at the projection and v the speed commanded this tick. de/dt is the finite
// difference of e, low-passed at derivative_cutoff_hz. Anti-windup, three ways: the integral
// term ki * integral(e) is clamped to +-integral_max_radps; e is integrated only while
// |e| <= integral_zone_m (integral separation: a large initial offset is removed by the P and
// yaw terms and does not charge the integrator); and it is not advanced in a tick whose raw
// yaw rate exceeds limits.max_angular in the direction the error pushes it (conditional
// integration).
#pragma once

#include "control/control_laws.h"
#include "control/tracker.h"

namespace carbench::control {

struct PidParams {
  double kp = 4.0;
  double ki = 1.0;
  double kd = 0.0;
  double k_yaw = 2.0;
  double integral_max_radps = 0.3;
  double integral_zone_m = 0.05;
  double derivative_cutoff_hz = 5.0;
  bool curvature_feedforward = true;
  TrackingParams tracking;

  template <class V>
  void visit(V& v) {
    v.num("kp", kp, {.unit = "rad/s per m", .min = 0.0, .max = 1000.0, .doc = "proportional gain on the cross-track error"});
    v.num("ki", ki, {.unit = "rad/s per m s", .min = 0.0, .max = 1000.0, .doc = "integral gain on the cross-track error"});
    v.num("kd", kd, {.unit = "rad/s per m/s", .min = 0.0, .max = 1000.0, .doc = "derivative gain on the cross-track error"});
    v.num("k_yaw", k_yaw, {.unit = "1/s", .min = 0.0, .max = 1000.0, .doc = "gain on the heading error (path yaw - car yaw)"});
    v.num("integral_max_radps", integral_max_radps, {.unit = "rad/s", .min = 0.0, .max = 50.0, .doc = "anti-windup: largest absolute value of the integral term ki * integral(e)"});
    v.num("integral_zone_m", integral_zone_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "anti-windup: e is integrated only while its magnitude is at most this (integral separation); large = always"});
    v.num("derivative_cutoff_hz", derivative_cutoff_hz, {.unit = "Hz", .min = 0.0, .max = 1000.0, .doc = "low-pass cutoff of the error derivative; 0 = unfiltered"});
    v.flag("curvature_feedforward", curvature_feedforward, "add omega_ff = v * kappa of the path at the projection");
    tracking.visit(v);
  }

  PidGains gains() const { return {kp, ki, kd, k_yaw}; }
};

class Pid final : public PathTracker {
 public:
  explicit Pid(const PidParams& params = {});
  const PidParams& params() const { return params_; }
  // The integral of the cross-track error (m s), for tests and debugging.
  double integral() const { return integral_; }

 protected:
  double steer(const TrackingState& state) override;
  void resetLaw() override;

 private:
  PidParams params_;
  double integral_ = 0.0;
  double previous_e_ = 0.0;
  bool have_previous_ = false;
  LowPassFilter rate_filter_;
};

}  // namespace carbench::control

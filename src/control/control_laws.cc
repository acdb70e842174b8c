#include "control/control_laws.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::control {

double fieldDefaultLookahead(double speed_mps) {
  const double v = std::abs(speed_mps);
  // The field curve verbatim; its first piece ends at 0.15 m and the second starts at 0.20 m.
  if (v < 0.2) return 0.15;
  if (v <= 0.4) return 0.2 + (v - 0.2) * 0.5;
  if (v <= 0.6) return 0.3 + (v - 0.4) * 0.3;
  return 0.36;
}

double tableLookahead(std::span<const LookaheadBreakpoint> table, double speed_mps) {
  if (table.empty()) return 0.0;
  const double v = std::abs(speed_mps);
  if (v <= table.front().v) return table.front().l;
  if (v >= table.back().v) return table.back().l;
  for (std::size_t i = 0; i + 1 < table.size(); ++i) {
    const auto& a = table[i];
    const auto& b = table[i + 1];
    if (v <= b.v) {
      const double f = b.v > a.v ? (v - a.v) / (b.v - a.v) : 1.0;
      return a.l + f * (b.l - a.l);
    }
  }
  return table.back().l;
}

double polynomialLookahead(std::span<const double> coefficients, double speed_mps) {
  const double v = std::abs(speed_mps);
  double l = 0.0;
  for (auto it = coefficients.rbegin(); it != coefficients.rend(); ++it) l = l * v + *it;
  return l;
}

double gainLookahead(double gain_s, double speed_mps, double min_m, double max_m) {
  return std::clamp(gain_s * std::abs(speed_mps), min_m, max_m);
}

double lookaheadDistance(const LookaheadCurve& curve, double speed_mps) {
  double l = 0.0;
  switch (curve.mode) {
    case LookaheadCurve::Mode::kFieldDefault: l = fieldDefaultLookahead(speed_mps); break;
    case LookaheadCurve::Mode::kTable: l = tableLookahead(curve.table, speed_mps); break;
    case LookaheadCurve::Mode::kPolynomial: l = polynomialLookahead(curve.polynomial, speed_mps); break;
    case LookaheadCurve::Mode::kGain: l = curve.gain_s * std::abs(speed_mps); break;
  }
  return std::clamp(l, curve.min_m, curve.max_m);
}

double purePursuitCurvature(double goal_x, double goal_y) {
  const double l2 = goal_x * goal_x + goal_y * goal_y;
  if (l2 < 1e-12) return 0.0;
  return 2.0 * goal_y / l2;
}

double purePursuitFeedForwardOmega(double v, double kappa_pp, double kappa_pp_on_path, double kappa_path, double gain) {
  return v * (kappa_pp + gain * (kappa_path - kappa_pp_on_path));
}

double timeScaledLookahead(double speed_mps, double lookahead_time_s, double min_m, double max_m) {
  return std::clamp(std::abs(speed_mps) * lookahead_time_s, min_m, max_m);
}

namespace {
// |v| brought down to `scaled` (>= 0) but not below min(|v|, floor), with the sign of v.
double lowerSpeed(double v, double scaled, double floor) {
  const double mag = std::abs(v);
  const double out = std::min(mag, std::max(scaled, std::min(mag, floor)));
  return v < 0.0 ? -out : out;
}
}  // namespace

double curvatureRegulatedSpeed(double v, double curvature, double min_radius_m, double min_speed_mps) {
  const double k = std::abs(curvature);
  if (k < 1e-12 || 1.0 / k >= min_radius_m) return v;
  return lowerSpeed(v, std::abs(v) * (1.0 / k) / min_radius_m, min_speed_mps);
}

double approachScaledSpeed(double v, double remaining_m, double scaling_dist_m, double min_speed_mps) {
  if (scaling_dist_m <= 0.0 || remaining_m >= scaling_dist_m) return v;
  return lowerSpeed(v, std::abs(v) * std::max(0.0, remaining_m) / scaling_dist_m, min_speed_mps);
}

core::Pose2 circleSegmentExit(const core::Pose2& a, const core::Pose2& b, double r) {
  // |a + t (b - a)|^2 = r^2, a quadratic in t; the larger root is where the segment leaves.
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double qa = dx * dx + dy * dy;
  const double qb = 2.0 * (a.x * dx + a.y * dy);
  const double qc = a.x * a.x + a.y * a.y - r * r;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (qa < 1e-18 || disc < 0.0) return b;
  const double t = (-qb + std::sqrt(disc)) / (2.0 * qa);
  if (t < 0.0 || t > 1.0) return b;
  return {a.x + t * dx, a.y + t * dy, a.yaw + t * core::angleDiff(b.yaw, a.yaw)};
}

core::Pose2 predictPose(const core::Pose2& pose, double v, double omega, double horizon_s) {
  const double dyaw = omega * horizon_s;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double dx_body = 0.0, dy_body = 0.0;  // displacement in the starting body frame
  if (std::abs(dyaw) < 1e-9) {
    // Straight line; the second-order term keeps the limit smooth as omega -> 0.
    dx_body = v * horizon_s;
    dy_body = 0.5 * v * horizon_s * dyaw;
  } else {
    const double r = v / omega;
    dx_body = r * std::sin(dyaw);
    dy_body = r * (1.0 - std::cos(dyaw));
  }
  return {pose.x + c * dx_body - s * dy_body, pose.y + s * dx_body + c * dy_body, core::wrapAngle(pose.yaw + dyaw)};
}

double lowPassAlpha(double dt, double cutoff_hz) {
  if (cutoff_hz <= 0.0) return 1.0;
  if (dt <= 0.0) return 0.0;
  const double tau = 1.0 / (2.0 * core::kPi * cutoff_hz);
  return 1.0 - std::exp(-dt / tau);
}

double lowPassStep(double previous, double input, double dt, double cutoff_hz) {
  return previous + lowPassAlpha(dt, cutoff_hz) * (input - previous);
}

double LowPassFilter::update(double input, double dt) {
  if (!initialized_ && seed_with_first_) {
    value_ = input;
  } else {
    value_ = lowPassStep(value_, input, dt, cutoff_hz_);
  }
  initialized_ = true;
  return value_;
}

double stanleyAngle(double heading_error, double e, double speed, const StanleyGains& gains) {
  return heading_error + std::atan2(gains.k_cross_track * e, gains.softening + std::abs(speed));
}

double stanleyOmega(double heading_error, double e, double speed, double v_ff, double kappa,
                    const StanleyGains& gains) {
  return v_ff * kappa + gains.k_heading * stanleyAngle(heading_error, e, speed, gains);
}

double pidOmega(double e, double integral, double e_rate, double heading_error, double v_ff, double kappa,
                const PidGains& gains) {
  return v_ff * kappa + gains.kp * e + gains.ki * integral + gains.kd * e_rate + gains.k_yaw * heading_error;
}

double sat(double x) { return std::clamp(x, -1.0, 1.0); }

double switchingFunction(double s, double phi, Switching kind) {
  if (phi <= 0.0) return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
  return kind == Switching::kTanh ? std::tanh(s / phi) : sat(s / phi);
}

double slidingSurface(double e, double heading_error, double lambda) { return std::sin(heading_error) + lambda * e; }

double slidingModeOmega(double e, double heading_error, double v, double kappa, const SlidingModeGains& gains) {
  const double s = slidingSurface(e, heading_error, gains.lambda);
  const double c = std::max(std::cos(heading_error), 0.2);
  const double reach = gains.k_switch * switchingFunction(s, gains.boundary_layer, gains.switching) + gains.k_reach * s;
  return v * kappa + v * (reach + gains.lambda * std::sin(heading_error)) / c;
}

}  // namespace carbench::control

// Control laws as pure functions, in the spirit of Nav2's regulation_functions.hpp: each takes
// numbers and returns numbers, keeps no state and needs no path, clock or simulator, so each can
// be unit-tested by hand. The controllers (pure_pursuit.h, stanley.h, pid.h, sliding_mode.h)
// are thin stateful wrappers around them.
//
// Sign conventions shared by every law (REP-103: x forward, y left, yaw counter-clockwise):
//   e              m    cross-track error of the PATH seen from the car: positive when the path
//                       lies to the car's left (e = -PathProjection::lateral);
//   heading_error  rad  path yaw minus car yaw, wrapped to [-pi, pi): positive when the path
//                       points to the left of the car's heading.
// With these signs a positive e or heading error asks for a positive (left, CCW) yaw rate, and
// the kinematics of a unicycle moving at speed v along a path of curvature kappa are, to first
// order, de/dt = v * sin(heading_error) and d(heading_error)/dt = v * kappa - omega.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/se2.h"

namespace carbench::control {

// ---------------------------------------------------------------------------------------------
// Lookahead distance as a function of speed.

// The field-practice lookahead curve (m) for a speed (m/s; its magnitude is used):
//   |v| <  0.2          L = 0.15
//   0.2 <= |v| <= 0.4   L = 0.2 + (|v| - 0.2) * 0.5     (0.20 .. 0.30)
//   0.4 <  |v| <= 0.6   L = 0.3 + (|v| - 0.4) * 0.3     (0.30 .. 0.36)
//   |v| >  0.6          L = 0.36
// Kept exactly as the field practice wrote it, including its discontinuity: at 0.2 m/s the
// curve jumps from 0.15 m to 0.20 m (it is continuous at 0.4 and 0.6 m/s). Exactly 0.2 m/s
// belongs to the second piece. Use mode "table" for a continuous variant.
double fieldDefaultLookahead(double speed_mps);

// One breakpoint of a lookahead table.
struct LookaheadBreakpoint {
  double v = 0.0;  // m/s
  double l = 0.0;  // m
};

// Linear interpolation in a table sorted by strictly increasing v; held constant beyond the
// first and last breakpoints. An empty table returns 0.
double tableLookahead(std::span<const LookaheadBreakpoint> table, double speed_mps);

// L = c[0] + c[1] |v| + c[2] |v|^2 + ... (Horner). An empty list returns 0.
double polynomialLookahead(std::span<const double> coefficients, double speed_mps);

// L = gain_s * |v|, clamped to [min_m, max_m] (min_m <= max_m).
double gainLookahead(double gain_s, double speed_mps, double min_m, double max_m);

// A complete lookahead curve: one of the shapes above, its result clamped to [min_m, max_m]
// (min_m <= max_m, which the pure-pursuit parameters check when they are read).
struct LookaheadCurve {
  enum class Mode { kFieldDefault, kTable, kPolynomial, kGain };
  Mode mode = Mode::kFieldDefault;
  std::vector<LookaheadBreakpoint> table;  // mode kTable
  std::vector<double> polynomial;          // mode kPolynomial, c0 first
  double gain_s = 0.5;                     // mode kGain
  double min_m = 0.1;                      // clamp applied to every mode
  double max_m = 1.0;
};

// The lookahead distance (m) of `curve` at a speed (m/s).
double lookaheadDistance(const LookaheadCurve& curve, double speed_mps);

// ---------------------------------------------------------------------------------------------
// Pure pursuit.

// Curvature (1/m, positive turns left) of the circular arc that leaves the robot's origin
// tangent to its x axis and passes through the goal (goal_x, goal_y), given in the robot frame
// (m): kappa = 2 * y / L^2 with L^2 = x^2 + y^2. A goal at the origin returns 0.
double purePursuitCurvature(double goal_x, double goal_y);

// Curvature feed-forward for pure pursuit: the yaw rate (rad/s) at speed v (m/s) that keeps the
// pure-pursuit feedback but steers the path's own curvature where the car is on the path,
//   omega = v * (kappa_pp + gain * (kappa_path - kappa_pp_on_path)),
// kappa_pp the pure-pursuit curvature from the car to its goal, kappa_pp_on_path the curvature
// pure pursuit would command from the path point (the projection, with the path heading) to the
// same goal, kappa_path the path's curvature (1/m each). gain 0 is plain pure pursuit; with
// gain 1 a car exactly on the path commands v * kappa_path (no corner cutting) and the pure
// pursuit term only corrects the deviation.
double purePursuitFeedForwardOmega(double v, double kappa_pp, double kappa_pp_on_path, double kappa_path, double gain);

// ---------------------------------------------------------------------------------------------
// Regulated pure pursuit (the heuristics of Nav2's regulated pure pursuit, written here from its
// documentation).

// The lookahead (m) from speed and time: |v| * lookahead_time_s clamped to [min_m, max_m]
// (min_m <= max_m, which the regulated-pure-pursuit parameters check when they are read).
double timeScaledLookahead(double speed_mps, double lookahead_time_s, double min_m, double max_m);

// Curvature-regulated speed: on a turn tighter than min_radius_m (radius = 1 / |curvature|) the
// speed is scaled by radius / min_radius_m, but not below min(|v|, min_speed_mps); otherwise v.
// Keeps the sign of v; never raises |v|.
double curvatureRegulatedSpeed(double v, double curvature, double min_radius_m, double min_speed_mps);

// Approach-speed scaling: within scaling_dist_m of the goal (remaining_m, along the path) the
// speed is scaled by remaining_m / scaling_dist_m, but not below min(|v|, min_speed_mps).
// Keeps the sign of v; never raises |v|; scaling_dist_m <= 0 disables.
double approachScaledSpeed(double v, double remaining_m, double scaling_dist_m, double min_speed_mps);

// The point where a circle of radius r (m) about the origin leaves the segment a -> b (both
// given relative to the circle's centre): the intersection with the largest segment parameter
// in [0, 1]. Requires |a| <= r <= |b|; returns b when there is no intersection (degenerate input).
core::Pose2 circleSegmentExit(const core::Pose2& a, const core::Pose2& b, double r);

// ---------------------------------------------------------------------------------------------
// Delay compensation.

// Smith-predictor-style forward prediction: the pose after moving for `horizon_s` seconds at a
// constant forward speed v (m/s) and yaw rate omega (rad/s), integrated exactly as a circular
// arc (a straight line when |omega| is tiny). A negative horizon predicts backwards.
core::Pose2 predictPose(const core::Pose2& pose, double v, double omega, double horizon_s);

// ---------------------------------------------------------------------------------------------
// First-order low-pass filter y' = (x - y) / tau, tau = 1 / (2 pi cutoff_hz).

// The smoothing factor of one step of length dt (s), from the exact zero-order-hold
// discretisation: alpha = 1 - exp(-dt / tau), so a unit step reaches 1 - exp(-t / tau) after
// t = n * dt exactly. A cutoff <= 0 means "no filtering" (alpha = 1); dt <= 0 gives alpha = 0.
double lowPassAlpha(double dt, double cutoff_hz);

// One filter step: previous + alpha * (input - previous).
double lowPassStep(double previous, double input, double dt, double cutoff_hz);

// The filter with its state. The first sample after construction or reset() seeds the output
// (no start-up transient from zero) unless `seed_with_first` is false.
class LowPassFilter {
 public:
  explicit LowPassFilter(double cutoff_hz = 10.0, bool seed_with_first = true)
      : cutoff_hz_(cutoff_hz), seed_with_first_(seed_with_first) {}
  double update(double input, double dt);
  double value() const { return value_; }
  void reset(double value = 0.0) {
    value_ = value;
    initialized_ = false;
  }

 private:
  double cutoff_hz_;
  bool seed_with_first_;
  double value_ = 0.0;
  bool initialized_ = false;
};

// ---------------------------------------------------------------------------------------------
// Stanley, adapted to a differential drive.

struct StanleyGains {
  double k_cross_track = 2.0;  // 1/s, the classic Stanley gain k
  double softening = 0.1;      // m/s, keeps the cross-track term finite at low speed
  double k_heading = 3.0;      // 1/s, how fast the heading is turned onto the Stanley steering angle
};

// The Stanley steering angle (rad): delta = heading_error + atan2(k * e, softening + |v|)
// (Hoffmann et al. 2007, evaluated at the axle centre instead of a front axle).
double stanleyAngle(double heading_error, double e, double speed, const StanleyGains& gains);

// The yaw rate (rad/s) of the differential-drive Stanley law:
//   omega = v_ff * kappa + k_heading * delta,
// i.e. curvature feed-forward plus a proportional loop that turns the car through the Stanley
// angle. Linearised, e decays at rate k * |v| / (|v| + softening) once the heading loop settles.
double stanleyOmega(double heading_error, double e, double speed, double v_ff, double kappa,
                    const StanleyGains& gains);

// ---------------------------------------------------------------------------------------------
// PID on the cross-track error.

struct PidGains {
  double kp = 4.0;     // rad/s per m
  double ki = 1.0;     // rad/s per (m s)
  double kd = 0.0;     // rad/s per (m/s)
  double k_yaw = 2.0;  // rad/s per rad of heading error
};

// omega = v_ff * kappa + kp * e + ki * integral + kd * e_rate + k_yaw * heading_error, with
// integral (m s) the integral of e and e_rate (m/s) its derivative.
double pidOmega(double e, double integral, double e_rate, double heading_error, double v_ff, double kappa,
                const PidGains& gains);

// ---------------------------------------------------------------------------------------------
// Sliding-mode tracking (kinematic, in arc length).

enum class Switching { kTanh, kSat };

// Saturation sat(x) = clamp(x, -1, 1).
double sat(double x);

// The switching function of the boundary layer: tanh(s / phi) or sat(s / phi); sign(s) when
// phi <= 0 (no boundary layer: chatters).
double switchingFunction(double s, double phi, Switching kind);

struct SlidingModeGains {
  double lambda = 3.0;          // 1/m, slope of the sliding surface
  double k_switch = 1.0;        // 1/m, switching (robustness) gain Q
  double k_reach = 2.0;         // 1/m, proportional reaching gain P
  double boundary_layer = 0.2;  // boundary-layer width phi (s is dimensionless)
  Switching switching = Switching::kTanh;
};

// Sliding surface (dimensionless) s = sin(heading_error) + lambda * e. Since
// de/dt = v * sin(heading_error), s = (de/dt + lambda * v * e) / v: the textbook surface
// de/dt + lambda' * e with lambda' = lambda * v, written per metre travelled so that it can be
// reached at any speed (the time-domain surface would ask for |sin| > 1 when the car is slow).
double slidingSurface(double e, double heading_error, double lambda);

// The kinematic sliding-mode yaw rate (rad/s) at forward speed v (m/s) and path curvature kappa.
// With the reaching law ds/dt = -v * (Q * f(s / phi) + P * s) (constant plus proportional
// reaching, Gao and Hung 1993, in arc length), solving
// ds/dt = cos(heading_error) * (v * kappa - omega) + lambda * v * sin(heading_error) for omega:
//   omega = v * kappa + v * (Q * f(s / phi) + P * s + lambda * sin(heading_error)) / c,
//   c = max(cos(heading_error), 0.2),
// where f is tanh or sat (the boundary layer that avoids chattering) and c bounds the division
// when the car is far off heading. Every term scales with v: a car at rest is not turned, and
// on the surface e decays as exp(-lambda * distance travelled).
double slidingModeOmega(double e, double heading_error, double v, double kappa, const SlidingModeGains& gains);

}  // namespace carbench::control

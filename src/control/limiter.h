// Velocity and acceleration limits on a (v, omega) command: pure functions plus the `limits`
// parameter section that every controller has (controller.limits.max_linear, ...).
#pragma once

#include "core/params.h"

namespace carbench::control {

// A velocity command: forward speed (m/s) and yaw rate (rad/s).
struct VelocityCommand {
  double v = 0.0;
  double omega = 0.0;
};

struct LimitParams {
  double max_linear = 0.7;         // m/s
  double max_angular = 3.0;        // rad/s
  double max_linear_accel = 1.0;   // m/s^2, 0 disables
  double max_angular_accel = 6.0;  // rad/s^2, 0 disables

  template <class V>
  void visit(V& v) {
    v.num("max_linear", max_linear, {.unit = "m/s", .min = 0.01, .max = 10.0, .doc = "largest absolute forward speed; a faster command is scaled down together with its yaw rate (same turning radius)"});
    v.num("max_angular", max_angular, {.unit = "rad/s", .min = 0.01, .max = 50.0, .doc = "largest absolute yaw rate, clamped after the speed scaling"});
    v.num("max_linear_accel", max_linear_accel, {.unit = "m/s^2", .min = 0.0, .max = 100.0, .doc = "largest change of the forward speed command per second, relative to the previous command; 0 disables"});
    v.num("max_angular_accel", max_angular_accel, {.unit = "rad/s^2", .min = 0.0, .max = 1000.0, .doc = "largest change of the yaw rate command per second, relative to the previous command; 0 disables"});
  }
};

// Velocity limiter: when |v| > max_linear, v and omega are scaled by the same factor (the
// turning radius v / omega is kept); then |omega| is clamped to max_angular.
VelocityCommand limitVelocity(const VelocityCommand& cmd, double max_linear, double max_angular);

// Acceleration limiter: v moves from previous.v towards cmd.v by at most max_linear_accel * dt,
// omega from previous.omega by at most max_angular_accel * dt, each independently. A limit of 0
// disables that axis; dt <= 0 disables both.
VelocityCommand limitAcceleration(const VelocityCommand& cmd, const VelocityCommand& previous, double dt,
                                  double max_linear_accel, double max_angular_accel);

// The forward-speed part alone: |v| <= max_linear, then the linear acceleration limit. The
// controllers use it to choose an achievable speed before they compute the yaw rate.
double limitLinear(double v, double previous_v, double dt, const LimitParams& limits);

// The full limiter every controller output passes: limitVelocity, then limitAcceleration, then
// a final clamp to the velocity limits (which matters only when `previous` itself was outside
// them).
VelocityCommand applyLimits(const VelocityCommand& cmd, const VelocityCommand& previous, double dt,
                            const LimitParams& limits);

}  // namespace carbench::control

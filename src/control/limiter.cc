#include "control/limiter.h"

#include <algorithm>
#include <cmath>

namespace carbench::control {
namespace {

double stepTowards(double target, double previous, double max_step) {
  return std::clamp(target, previous - max_step, previous + max_step);
}

}  // namespace

VelocityCommand limitVelocity(const VelocityCommand& cmd, double max_linear, double max_angular) {
  VelocityCommand out = cmd;
  if (std::abs(out.v) > max_linear) {
    const double scale = max_linear / std::abs(out.v);
    out.v *= scale;
    out.omega *= scale;
  }
  out.omega = std::clamp(out.omega, -max_angular, max_angular);
  return out;
}

VelocityCommand limitAcceleration(const VelocityCommand& cmd, const VelocityCommand& previous, double dt,
                                  double max_linear_accel, double max_angular_accel) {
  VelocityCommand out = cmd;
  if (dt <= 0.0) return out;
  if (max_linear_accel > 0.0) out.v = stepTowards(cmd.v, previous.v, max_linear_accel * dt);
  if (max_angular_accel > 0.0) out.omega = stepTowards(cmd.omega, previous.omega, max_angular_accel * dt);
  return out;
}

double limitLinear(double v, double previous_v, double dt, const LimitParams& limits) {
  v = std::clamp(v, -limits.max_linear, limits.max_linear);
  if (dt > 0.0 && limits.max_linear_accel > 0.0) v = stepTowards(v, previous_v, limits.max_linear_accel * dt);
  return std::clamp(v, -limits.max_linear, limits.max_linear);
}

VelocityCommand applyLimits(const VelocityCommand& cmd, const VelocityCommand& previous, double dt,
                            const LimitParams& limits) {
  VelocityCommand out = limitVelocity(cmd, limits.max_linear, limits.max_angular);
  out = limitAcceleration(out, previous, dt, limits.max_linear_accel, limits.max_angular_accel);
  out.v = std::clamp(out.v, -limits.max_linear, limits.max_linear);
  out.omega = std::clamp(out.omega, -limits.max_angular, limits.max_angular);
  return out;
}

}  // namespace carbench::control

// The drive motors' dynamics, computed explicitly each physics step: a first-order lag on the
// wheel-speed target, then a speed loop whose torque is clipped at the motor's limit.
//
// Why not MuJoCo's velocity servo (dyntype="filter", biastype="affine")? With the implicit
// integrator, MuJoCo 2.2.2 integrates the servo's velocity derivative even while forcerange
// clips the force, so a saturated wheel is braked by a damping that is not there: the wheel
// spins up far slower than its torque allows. Computing the torque here keeps the clip exact.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "sim/car_params.h"

namespace carbench::sim {

class MotorModel {
 public:
  explicit MotorModel(const MotorParams& p) : p_(p) {}

  // Targets and wheel speeds in rad/s; returns the torque of each motor in N m.
  std::array<double, 2> torque(const std::array<double, 2>& target, const std::array<double, 2>& wheel_speed,
                               double dt) {
    const double a = 1.0 - std::exp(-dt / p_.tau_s);
    std::array<double, 2> out{};
    for (int w = 0; w < 2; ++w) {
      lagged_[w] += a * (target[w] - lagged_[w]);
      out[w] = std::clamp(p_.servo_gain * (lagged_[w] - wheel_speed[w]), -p_.max_torque_nm, p_.max_torque_nm);
    }
    return out;
  }
  const std::array<double, 2>& lagged() const { return lagged_; }

 private:
  MotorParams p_;
  std::array<double, 2> lagged_{};
};

}  // namespace carbench::sim

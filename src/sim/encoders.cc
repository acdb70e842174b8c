#include "sim/encoders.h"

#include <cmath>

#include "core/angles.h"

namespace carbench::sim {

EncoderModel::EncoderModel(const EncoderParams& params, std::uint64_t seed)
    : params_(params), rng_(seed, "encoders") {}

core::WheelEncoders EncoderModel::sample(double stamp, const std::array<double, 2>& wheel_angle) {
  core::WheelEncoders msg;
  msg.stamp = stamp;
  msg.ticks_per_rev = params_.ticks_per_rev;
  const double ticks_per_rad = params_.ticks_per_rev / (2.0 * core::kPi);
  for (int w = 0; w < 2; ++w) {
    const auto raw = static_cast<std::int64_t>(std::floor(wheel_angle[w] * ticks_per_rad));
    if (first_) raw_[w] = raw;
    std::int64_t delta = raw - raw_[w];
    raw_[w] = raw;
    if (params_.missed_tick_prob > 0.0) {
      const std::int64_t n = delta < 0 ? -delta : delta;
      std::int64_t missed = 0;
      for (std::int64_t i = 0; i < n; ++i) missed += rng_.bernoulli(params_.missed_tick_prob) ? 1 : 0;
      delta += delta < 0 ? missed : -missed;
    }
    if (first_) count_[w] = raw;
    else count_[w] += delta;
    msg.ticks[w] = count_[w];
    msg.position[w] = static_cast<double>(count_[w]) / ticks_per_rad;
    msg.velocity[w] = first_ ? 0.0 : static_cast<double>(count_[w] - last_count_[w]) / ticks_per_rad * params_.timing.rate_hz;
    last_count_[w] = count_[w];
  }
  first_ = false;
  return msg;
}

}  // namespace carbench::sim

// Quadrature wheel encoders: quantised counts, optional missed ticks.
#pragma once

#include <array>
#include <cstdint>

#include "core/messages.h"
#include "core/random.h"
#include "sim/sensor_timing.h"

namespace carbench::sim {

struct EncoderParams {
  SensorTiming timing{true, 100.0, 0.0, 0.002};
  int ticks_per_rev = 1320;
  double missed_tick_prob = 0.0;

  template <class V>
  void visit(V& v) {
    timing.visit(v);
    v.integer("ticks_per_rev", ticks_per_rev, {.unit = "ticks", .min = 1, .max = 1000000, .doc = "counts per wheel revolution (after the gearbox)"});
    v.num("missed_tick_prob", missed_tick_prob, {.unit = "", .min = 0.0, .max = 0.5, .doc = "probability that one tick is lost"});
  }
};

class EncoderModel {
 public:
  EncoderModel(const EncoderParams& params, std::uint64_t seed);
  // `wheel_angle` is the true joint angle of {left, right} in rad.
  core::WheelEncoders sample(double stamp, const std::array<double, 2>& wheel_angle);

 private:
  EncoderParams params_;
  core::RandomStream rng_;
  std::array<std::int64_t, 2> raw_{};
  std::array<std::int64_t, 2> count_{};
  std::array<std::int64_t, 2> last_count_{};
  bool first_ = true;
};

}  // namespace carbench::sim

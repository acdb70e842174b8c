// Rate, phase and latency shared by every sensor: a sample taken at t (stamp) is delivered to
// the stack at t + latency.
#pragma once

#include "core/params.h"
#include "core/time.h"

namespace carbench::sim {

struct SensorTiming {
  bool enabled = true;
  double rate_hz = 100.0;
  double phase_s = 0.0;
  double latency_s = 0.0;

  // Listed flat in the sensor's own section (imu.rate_hz, not imu.timing.rate_hz).
  template <class V>
  void visit(V& v) {
    v.flag("enabled", enabled, "produce this sensor's messages");
    v.num("rate_hz", rate_hz, {.unit = "Hz", .min = 0.1, .max = 1000.0, .doc = "sample rate (at most the physics rate)"});
    v.num("phase_s", phase_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "time of the first sample"});
    v.num("latency_s", latency_s, {.unit = "s", .min = 0.0, .max = 2.0, .doc = "delay from measurement to delivery"});
  }
  core::PeriodicSchedule schedule() const { return core::PeriodicSchedule(rate_hz, phase_s); }
};

}  // namespace carbench::sim

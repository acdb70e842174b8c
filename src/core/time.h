// Simulated time. The runner counts time in integer nanoseconds so that periodic tasks at
// rates that do not divide each other (50 Hz controller, 30 Hz driver, 1 kHz physics) never
// accumulate rounding error; messages carry stamps in seconds as ROS messages do.
#pragma once

#include <cmath>
#include <cstdint>

namespace carbench::core {

using Nanos = std::int64_t;

inline constexpr Nanos kNanosPerSecond = 1'000'000'000;

inline Nanos toNanos(double seconds) { return static_cast<Nanos>(std::llround(seconds * 1e9)); }
inline double toSeconds(Nanos t) { return static_cast<double>(t) * 1e-9; }

// A periodic task: tick k happens at phase + round(k / rate). Computing each tick from k
// (instead of adding a rounded period) keeps a 30 Hz task exactly on its grid forever. The next
// tick's time is kept, so the test every physics step makes is one comparison.
class PeriodicSchedule {
 public:
  PeriodicSchedule() = default;
  PeriodicSchedule(double rate_hz, double phase_s) : rate_hz_(rate_hz), phase_(toNanos(phase_s)), next_time_(phase_) {}

  Nanos tickTime(std::int64_t k) const {
    return phase_ + static_cast<Nanos>(std::llround(static_cast<double>(k) * 1e9 / rate_hz_));
  }
  // True once per tick: the first time it is called with now >= the next tick time.
  bool due(Nanos now) const { return now >= next_time_; }
  Nanos nextTime() const { return next_time_; }
  void advance() { next_time_ = tickTime(++next_); }
  void reset() {
    next_ = 0;
    next_time_ = phase_;
  }
  double rate() const { return rate_hz_; }
  double period() const { return 1.0 / rate_hz_; }

 private:
  double rate_hz_ = 1.0;
  Nanos phase_ = 0;
  std::int64_t next_ = 0;
  Nanos next_time_ = 0;  // tickTime(next_)
};

}  // namespace carbench::core

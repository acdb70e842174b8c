#include <gtest/gtest.h>

#include "core/time.h"

namespace carbench::core {
namespace {

TEST(PeriodicSchedule, ThirtyHertzStaysOnItsGrid) {
  PeriodicSchedule s(30.0, 0.0);
  // After 30000 ticks (1000 s) the tick is exactly on the second, no accumulated rounding.
  EXPECT_EQ(s.tickTime(30000), 1000 * kNanosPerSecond);
  EXPECT_EQ(s.tickTime(1), 33333333);
}

TEST(PeriodicSchedule, DueOncePerTick) {
  PeriodicSchedule s(100.0, 0.005);
  int ticks = 0;
  for (Nanos t = 0; t < kNanosPerSecond; t += 1'000'000) {
    if (s.due(t)) {
      s.advance();
      ++ticks;
    }
  }
  EXPECT_EQ(ticks, 100);
  EXPECT_EQ(s.tickTime(0), 5'000'000);
}

}  // namespace
}  // namespace carbench::core

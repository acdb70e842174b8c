// The driver model without a simulator: transport latency, queue drops, saturation, timeout.
#include <gtest/gtest.h>

#include "sim/driver.h"

namespace carbench::sim {
namespace {

constexpr double kR = 0.0325, kB = 0.165, kMax = 0.8 / 0.0325;

constexpr double kScale = 0.05;  // keeps the commands below the wheel-speed limit

core::Nanos ms(double t) { return core::toNanos(t / 1000.0); }

TEST(Driver, ConvertsWithNominalGeometry) {
  Driver d(DriverParams{}, kR, kB, kMax);
  const auto t = d.toWheelTargets({0.0, 0.4, 1.0});
  EXPECT_NEAR(t.speed[0], (0.4 - 1.0 * kB / 2) / kR, 1e-12);
  EXPECT_NEAR(t.speed[1], (0.4 + 1.0 * kB / 2) / kR, 1e-12);
}

TEST(Driver, SaturationClipsOrScales) {
  DriverParams p;
  Driver clip(p, kR, kB, kMax);
  const auto c = clip.toWheelTargets({0.0, 0.8, 2.0});
  EXPECT_DOUBLE_EQ(c.speed[1], kMax);
  EXPECT_LT(c.speed[0], kMax);
  p.saturation = "scale";
  Driver scale(p, kR, kB, kMax);
  const auto s = scale.toWheelTargets({0.0, 0.8, 2.0});
  const auto raw_l = (0.8 - 2.0 * kB / 2) / kR, raw_r = (0.8 + 2.0 * kB / 2) / kR;
  EXPECT_DOUBLE_EQ(s.speed[1], kMax);
  EXPECT_NEAR(s.speed[0] / s.speed[1], raw_l / raw_r, 1e-12) << "scaling keeps the turn radius";
}

TEST(Driver, CommandWaitsForTransportAndTheNextTick) {
  Driver d(DriverParams{}, kR, kB, kMax);  // 30 Hz, 30 ms
  d.publish({0.0, 0.4, 0.0});
  for (core::Nanos t = 0; t < ms(33); t += ms(1)) EXPECT_FALSE(d.update(t).has_value()) << t;
  // Arrived at 30 ms; the tick at 33.33 ms applies it (the first ms step at or after it is 34 ms).
  const auto applied = d.update(ms(34));
  ASSERT_TRUE(applied.has_value());
  EXPECT_NEAR(applied->speed[0], 0.4 / kR, 1e-12);
}

// Feeds 50 Hz commands with increasing value; returns the value the driver applies at t.
double appliedAfter(int queue_size, double seconds, std::int64_t* dropped) {
  DriverParams p;
  p.queue_size = queue_size;
  Driver d(p, kR, kB, kMax);
  double applied = 0.0;
  for (core::Nanos t = 0; t <= core::toNanos(seconds); t += ms(1)) {
    if (t % ms(20) == 0) d.publish({core::toSeconds(t), kScale * core::toSeconds(t), 0.0});  // value ~ publish time
    if (auto w = d.update(t)) applied = w->speed[0] * kR / kScale;
  }
  *dropped = d.dropped();
  return applied;
}

TEST(Driver, QueueSizeOneDropsButStaysFresh) {
  std::int64_t dropped = 0;
  const double applied = appliedAfter(1, 10.0, &dropped);
  // 500 commands into 300 ticks: about 200 dropped, and what is applied is recent.
  EXPECT_NEAR(static_cast<double>(dropped), 200.0, 5.0);
  EXPECT_GT(applied, 10.0 - 0.1);
}

TEST(Driver, LongQueueKeepsEverythingButLagsBehind) {
  std::int64_t dropped = 0;
  const double applied = appliedAfter(10, 10.0, &dropped);
  // The queue fills, then the oldest are dropped; the applied command is 10 queued commands
  // (~0.33 s at 30 Hz) old: the pitfall of a large queue on a slow driver.
  EXPECT_LT(applied, 10.0 - 0.15);
  EXPECT_GT(dropped, 150);
}

TEST(Driver, StopsWhenCommandsStop) {
  DriverParams p;
  p.cmd_timeout_s = 0.5;
  Driver d(p, kR, kB, kMax);
  d.publish({0.0, 0.4, 0.0});
  for (core::Nanos t = 0; t < ms(400); t += ms(1)) d.update(t);
  EXPECT_GT(d.targets().speed[0], 0.0);
  for (core::Nanos t = ms(400); t < ms(700); t += ms(1)) d.update(t);
  EXPECT_EQ(d.targets().speed[0], 0.0);
}

}  // namespace
}  // namespace carbench::sim

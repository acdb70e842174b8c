#include <cmath>

#include "core/angles.h"
#include "fixture.h"
#include "sim/encoders.h"

namespace carbench::sim {
namespace {

TEST(EncoderModel, QuantisesToTicks) {
  EncoderParams p;
  EncoderModel e(p, 1);
  const double tick = 2 * core::kPi / p.ticks_per_rev;
  e.sample(0.0, {0.0, 0.0});
  const auto m = e.sample(0.01, {10.4 * tick, -3.7 * tick});
  EXPECT_EQ(m.ticks[0], 10);
  EXPECT_EQ(m.ticks[1], -4);
  EXPECT_NEAR(m.position[0], 10 * tick, 1e-12);
  EXPECT_NEAR(m.velocity[0], 10 * tick * p.timing.rate_hz, 1e-9);
}

TEST(EncoderModel, MissedTicksLoseCounts) {
  EncoderParams p;
  p.missed_tick_prob = 0.1;
  EncoderModel e(p, 1);
  e.sample(0.0, {0.0, 0.0});
  const double revs = 100.0;
  const auto m = e.sample(1.0, {revs * 2 * core::kPi, 0.0});
  EXPECT_NEAR(static_cast<double>(m.ticks[0]), 0.9 * revs * p.ticks_per_rev, 0.01 * revs * p.ticks_per_rev);
}

class EncoderSimTest : public testing::MujocoTest {};

TEST_F(EncoderSimTest, RateAndVelocityAgainstTruth) {
  SimParams p = testing::quietParams();
  Simulator s(p, 1);
  testing::driveFor(s, 0.3, 0.0, 2.0);
  s.takeDelivered();
  std::vector<core::WheelEncoders> enc;
  while (s.time() < 3.0) {
    s.step();
    for (auto& m : s.takeDelivered()) {
      if (auto* x = std::get_if<core::WheelEncoders>(&m)) enc.push_back(*x);
    }
  }
  ASSERT_NEAR(enc.size(), 100.0, 1.0);
  const double wheel = s.truth().wheel_speed[0];
  const double quantum = 2 * core::kPi / p.encoders.ticks_per_rev * p.encoders.timing.rate_hz;
  EXPECT_NEAR(enc.back().velocity[0], wheel, quantum * 1.01);
  EXPECT_NEAR(enc.back().stamp - enc.front().stamp, 0.99, 1e-9);
}

}  // namespace
}  // namespace carbench::sim

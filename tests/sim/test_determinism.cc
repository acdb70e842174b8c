// A run is a pure function of (params, seed): identical streams for one seed, different
// streams for another.
#include <sstream>

#include "fixture.h"

namespace carbench::sim {
namespace {

// Every delivered message, serialised exactly (hex floats), with its delivery time.
std::string record(std::uint64_t seed) {
  SimParams p;
  p.world.file = "box_room";
  p.jp61.read_failure_prob = 0.05;
  p.encoders.missed_tick_prob = 0.01;
  p.lidar.dropout_prob = 0.01;
  Simulator s(p, seed);
  std::ostringstream out;
  out << std::hexfloat;
  core::PeriodicSchedule cmd(50.0, 0.0);
  while (s.time() < 3.0) {
    if (cmd.due(s.now())) {
      cmd.advance();
      s.publish({s.time(), 0.3, 0.5 * std::sin(s.time())});
    }
    s.step();
    for (auto& m : s.takeDelivered()) {
      out << s.now() << ' ';
      std::visit(
          [&](auto& x) {
            using T = std::decay_t<decltype(x)>;
            out << x.stamp << ' ';
            if constexpr (std::is_same_v<T, core::LaserScan>) {
              for (float r : x.ranges) out << r << ',';
            } else if constexpr (std::is_same_v<T, core::Imu>) {
              out << x.angular_velocity.transpose() << ' ' << x.linear_acceleration.transpose();
            } else if constexpr (std::is_same_v<T, core::YawAngle>) {
              out << x.yaw;
            } else if constexpr (std::is_same_v<T, core::WheelEncoders>) {
              out << x.ticks[0] << ' ' << x.ticks[1];
            } else if constexpr (std::is_same_v<T, core::GroundTruth>) {
              out << x.position.transpose() << ' ' << x.orientation.coeffs().transpose();
            }
          },
          m);
      out << '\n';
    }
  }
  return out.str();
}

class DeterminismTest : public testing::MujocoTest {};

TEST_F(DeterminismTest, SameSeedBitIdenticalDifferentSeedDiffers) {
  const std::string a = record(7);
  const std::string b = record(7);
  const std::string c = record(8);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "same seed must give bit-identical streams";
  EXPECT_FALSE(a == c) << "a different seed must change the noise";
}

}  // namespace
}  // namespace carbench::sim

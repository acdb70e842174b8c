// Lidar geometry in a known room, self-exclusion, a pitched mount, timing and motion distortion.
#include <cmath>
#include <limits>

#include "core/angles.h"
#include "fixture.h"

namespace carbench::sim {
namespace {

// Inner wall faces of worlds/box_room.xml.
constexpr double kXMin = -2.0, kXMax = 3.0, kYMin = -1.5, kYMax = 2.5;

double analyticRange(double ox, double oy, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  double best = std::numeric_limits<double>::infinity();
  if (c > 1e-12) best = std::min(best, (kXMax - ox) / c);
  if (c < -1e-12) best = std::min(best, (kXMin - ox) / c);
  if (s > 1e-12) best = std::min(best, (kYMax - oy) / s);
  if (s < -1e-12) best = std::min(best, (kYMin - oy) / s);
  return best;
}

class LidarTest : public testing::MujocoTest {
 protected:
  static SimParams roomParams() {
    SimParams p;
    p.world.file = "box_room";
    return p;
  }
  // The next scan delivered by the simulator.
  static core::LaserScan nextScan(Simulator& s) {
    for (int i = 0; i < 2000; ++i) {
      s.step();
      for (auto& m : s.takeDelivered()) {
        if (auto* scan = std::get_if<core::LaserScan>(&m)) return *scan;
      }
    }
    ADD_FAILURE() << "no scan delivered";
    return {};
  }
};

TEST_F(LidarTest, RangesMatchTheRoomWithinThreeSigma) {
  SimParams p = roomParams();
  Simulator s(p, 3);
  const core::LaserScan scan = nextScan(s);
  ASSERT_EQ(scan.ranges.size(), 360u);
  const double sigma = p.lidar.noise_std_m;
  const double ox = p.lidar.mount.x_m;  // car at the origin facing +x
  int within = 0;
  double sum = 0.0;
  for (int i = 0; i < 360; ++i) {
    const double a = scan.angle_min + i * scan.angle_increment;
    const double err = scan.ranges[i] - analyticRange(ox, 0.0, a);
    ASSERT_LT(std::abs(err), 5 * sigma) << "beam " << i;
    within += std::abs(err) < 3 * sigma;
    sum += err;
  }
  EXPECT_GE(within, 355) << "99.7% of beams should be within 3 sigma";
  EXPECT_NEAR(sum / 360, 0.0, 3 * sigma / std::sqrt(360.0));
}

TEST_F(LidarTest, NoiselessRangesAreExact) {
  SimParams p = roomParams();
  p.lidar.noise_std_m = 0.0;
  Simulator s(p, 3);
  const core::LaserScan scan = nextScan(s);
  for (int i = 0; i < 360; ++i) {
    const double a = scan.angle_min + i * scan.angle_increment;
    EXPECT_NEAR(scan.ranges[i], analyticRange(p.lidar.mount.x_m, 0.0, a), 2e-4) << "beam " << i;
  }
  EXPECT_NEAR(scan.angle_min, -core::kPi, 1e-12);
  EXPECT_NEAR(scan.angle_increment, 2 * core::kPi / 360, 1e-12);
}

TEST_F(LidarTest, TheCarNeverSeesItself) {
  SimParams p = roomParams();
  p.lidar.range_min_m = 0.0;
  p.lidar.noise_std_m = 0.0;
  p.lidar.mount.z_m = 0.0;  // level with the chassis and the wheels
  p.lidar.mount.x_m = 0.0;
  Simulator s(p, 3);
  const core::LaserScan scan = nextScan(s);
  for (float r : scan.ranges) EXPECT_GT(r, 1.0f);
}

TEST_F(LidarTest, PitchedMountSeesTheFloor) {
  SimParams p = roomParams();
  p.lidar.noise_std_m = 0.0;
  p.lidar.mount.pitch_rad = 0.2;
  Simulator s(p, 3);
  s.advance(0.2);
  const double height = s.data()->site_xpos[3 * mj_name2id(s.model(), mjOBJ_SITE, "lidar") + 2];
  const core::LaserScan scan = nextScan(s);
  // Straight ahead (beam 180 is angle 0) the beam meets the floor, not the wall at 3 m.
  EXPECT_NEAR(scan.ranges[180], height / std::sin(0.2), 0.01);
  // Behind, the beam looks up and hits the rear wall above the floor.
  EXPECT_GT(scan.ranges[0], 2.0);
}

TEST_F(LidarTest, RangeLimitsFollowRep117) {
  SimParams p;
  p.world.file = "flat";  // nothing to hit
  Simulator s(p, 3);
  const core::LaserScan scan = nextScan(s);
  for (float r : scan.ranges) EXPECT_TRUE(std::isinf(r) && r > 0);
  SimParams q = roomParams();
  q.lidar.dropout_prob = 1.0;
  Simulator s2(q, 3);
  for (float r : nextScan(s2).ranges) EXPECT_TRUE(std::isnan(r));
}

TEST_F(LidarTest, ScanStampAndDelivery) {
  SimParams p = roomParams();
  Simulator s(p, 3);
  std::vector<std::pair<double, double>> stamp_and_delivery;
  while (s.time() < 1.0) {
    s.step();
    for (auto& m : s.takeDelivered()) {
      if (auto* scan = std::get_if<core::LaserScan>(&m)) stamp_and_delivery.emplace_back(scan->stamp, s.time());
    }
  }
  ASSERT_GE(stamp_and_delivery.size(), 8u);
  for (std::size_t i = 0; i < stamp_and_delivery.size(); ++i) {
    EXPECT_NEAR(stamp_and_delivery[i].first, 0.1 * i, 1e-9);
    // Delivered after the last beam plus the latency (to the physics step).
    EXPECT_NEAR(stamp_and_delivery[i].second - stamp_and_delivery[i].first, 0.1 + p.lidar.timing.latency_s, 0.0015);
  }
}

TEST_F(LidarTest, TurningDistortsTheScan) {
  // Spinning in place, each beam is cast at its own time: beam i sees the room at the yaw of
  // t0 + i * time_increment, not at the yaw of the scan's stamp.
  SimParams p = roomParams();
  p.lidar.noise_std_m = 0.0;
  p.lidar.mount.x_m = 0.0;
  Simulator s(p, 3);
  testing::driveFor(s, 0.0, 2.0, 1.5);  // stops just before the scan that starts at 1.5 s
  s.takeDelivered();
  const auto start = s.truth();
  const double omega = start.angular_velocity.z();
  ASSERT_GT(omega, 1.5);
  core::LaserScan scan = nextScan(s);  // the scan still running since 1.4 s comes first
  if (scan.stamp < start.stamp - 1e-6) scan = nextScan(s);
  ASSERT_NEAR(scan.stamp, start.stamp, 1e-9);
  double timed_err = 0.0, static_err = 0.0;
  int n = 0;
  for (int i = 270; i < 360; ++i) {  // late beams, pointing forward-left
    const double a = scan.angle_min + i * scan.angle_increment;
    const double yaw_i = start.pose.yaw + omega * i * scan.time_increment;
    const double timed = analyticRange(start.pose.x, start.pose.y, yaw_i + a);
    const double at_stamp = analyticRange(start.pose.x, start.pose.y, start.pose.yaw + a);
    timed_err += std::abs(scan.ranges[i] - timed);
    static_err += std::abs(scan.ranges[i] - at_stamp);
    ++n;
  }
  EXPECT_LT(timed_err / n, 0.02) << "beams follow the pose at their own time";
  EXPECT_GT(static_err / n, 0.1) << "a scan taken at once would look different";
}

}  // namespace
}  // namespace carbench::sim

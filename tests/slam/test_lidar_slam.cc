#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/random.h"
#include "slam/lidar_slam.h"
#include "slam/synthetic_scans.h"

namespace carbench::slam {
namespace {

// Drives the square loop corridor (centre line 4 m from the middle) twice with drifting wheel
// odometry; SLAM must close the loop and end closer to the truth than odometry.
TEST(LidarSlam, ClosesTheLoopAndBeatsOdometry) {
  const auto world = test::loopWorld();
  std::vector<core::Pose2> truth;
  const double step = 0.1;
  for (int lap = 0; lap < 2; ++lap) {
    for (int side = 0; side < 4; ++side) {
      const double yaw = side * core::kPi / 2;
      const double corner[4][2] = {{-4, -4}, {4, -4}, {4, 4}, {-4, 4}};
      for (int k = 0; k < 80; ++k) {
        truth.push_back({corner[side][0] + k * step * std::cos(yaw), corner[side][1] + k * step * std::sin(yaw), core::wrapAngle(yaw)});
      }
    }
  }
  core::RandomStream rng(3, "slam_test");
  core::Pose2 odom = truth[0];
  SlamParams p;
  p.scan_context.min_time_gap_s = 10.0;
  LidarSlam slam(p);
  std::vector<core::Pose2> odo_traj;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) {
      core::Pose2 d = truth[i - 1].between(truth[i]);
      d.x *= 1.02;  // wheel radius error
      d.yaw += 0.004 + rng.normal(0, 0.002);  // yaw drift
      odom = odom.compose(d);
    }
    odo_traj.push_back(odom);
    core::LaserScan s = test::castScan(world, truth[i]);
    s.stamp = 0.1 * static_cast<double>(i);
    if (i == 5) s.ranges[10] = std::numeric_limits<float>::quiet_NaN();
    slam.addScan(s, odom);
  }
  slam.finish();
  const auto traj = slam.trajectory();
  ASSERT_EQ(traj.size(), truth.size());
  std::vector<core::Pose2> est;
  for (const auto& t : traj) est.push_back(t.pose);
  const double ate = ateRmse(est, truth);
  EXPECT_GE(slam.loops().size(), 1u);
  EXPECT_EQ(slam.stats().non_finite_ranges, 1);
  EXPECT_LT(ate, 0.05);
  EXPECT_LT(ate, ateRmse(odo_traj, truth));
  for (const auto& l : slam.loops()) {  // every closure is a true one
    const auto& a = truth[static_cast<std::size_t>(std::lround(slam.keyframes()[l.from].stamp / 0.1))];
    const auto& b = truth[static_cast<std::size_t>(std::lround(slam.keyframes()[l.to].stamp / 0.1))];
    EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y), 0.5);
  }
  const auto grid = slam.buildMap();
  EXPECT_GT(grid.width, 100);
}

}  // namespace
}  // namespace carbench::slam

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "slam/icp.h"
#include "slam/synthetic_scans.h"

namespace carbench::slam {
namespace {

TEST(Icp, RecoversKnownSe2Transform) {
  const auto world = test::roomWorld();
  const core::Pose2 a{0.3, -0.2, 0.1};
  const core::Pose2 b{0.55, -0.05, 0.22};  // true pose of b in a's frame: a.between(b)
  ScanFilterParams f;
  const Points2 pa = scanToPoints(test::castScan(world, a), f);
  const Points2 pb = scanToPoints(test::castScan(world, b), f);
  IcpTarget target(pa);
  IcpParams p;
  p.translation_eps_m = 1e-5;
  p.rotation_eps_rad = 1e-5;
  const IcpResult r = target.align(pb, {}, p);  // start at identity: 0.3 m and 0.12 rad off
  const core::Pose2 truth = a.between(b);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.pose.x, truth.x, 0.01);
  EXPECT_NEAR(r.pose.y, truth.y, 0.01);
  EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.005);
  EXPECT_LE(r.iterations, 20);
}

TEST(Icp, DegenerateCorridorIsReportedNotTrusted) {
  const auto world = test::corridorWorld();
  ScanFilterParams f;
  const Points2 pa = scanToPoints(test::castScan(world, {0, 0, 0}), f);
  const Points2 pb = scanToPoints(test::castScan(world, {0.5, 0.05, 0.02}), f);
  IcpTarget target(pa);
  const IcpResult r = target.align(pb, {}, IcpParams{});
  EXPECT_TRUE(r.degenerate);
  EXPECT_FALSE(r.ok);
}

TEST(Icp, TooFewPointsFails) {
  IcpTarget target(Points2{{1, 0}, {1, 0.1}, {1, 0.2}, {1, 0.3}});
  const IcpResult r = target.align(Points2{{1, 0}, {1, 0.1}}, {}, IcpParams{});
  EXPECT_FALSE(r.ok);
}

TEST(ScanFilter, RangeGateNanAndVoxel) {
  core::LaserScan s;
  s.angle_min = 0.0;
  s.angle_increment = 0.01;
  s.range_min = 0.0;
  s.range_max = 30.0;
  s.ranges = {1.0f, std::numeric_limits<float>::quiet_NaN(), 0.1f, 20.0f, std::numeric_limits<float>::infinity(),
              1.0f, std::numeric_limits<float>::quiet_NaN()};
  ScanStats st;
  ScanFilterParams f;
  f.voxel_m = 0.0;
  const Points2 pts = scanToPoints(s, f, 0, 0, &st);
  EXPECT_EQ(st.non_finite, 2);
  EXPECT_EQ(pts.size(), 2u);  // 0.1 m and 20 m are gated, inf is no return
  EXPECT_EQ(voxelFilter({{0.01, 0.01}, {0.02, 0.02}, {0.5, 0.5}}, 0.05).size(), 2u);
}

TEST(ScanFilter, DeskewUndoesRotationDuringScan) {
  // A robot turning at w sees beam i rotated back by w * tau_i; deskewing puts it where it was.
  core::LaserScan s;
  s.angle_min = 0.0;
  s.angle_increment = 0.0;
  s.time_increment = 0.01;
  s.range_min = 0.0;
  s.range_max = 30.0;
  s.ranges = {2.0f, 2.0f};
  ScanFilterParams f;
  f.voxel_m = 0.0;
  const Points2 pts = scanToPoints(s, f, 0.0, 1.0, nullptr);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_NEAR(std::atan2(pts[1].y(), pts[1].x()), 0.01, 1e-9);
}

}  // namespace
}  // namespace carbench::slam

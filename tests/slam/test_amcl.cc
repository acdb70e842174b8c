#include <cmath>

#include <gtest/gtest.h>

#include "core/random.h"
#include "slam/amcl.h"
#include "slam/synthetic_scans.h"

namespace carbench::slam {
namespace {

// Rasterizes line segments into a grid (occupied cells on the segments, free elsewhere).
core::OccupancyGrid rasterize(const std::vector<test::Segment>& world, double x0, double y0, double x1, double y1) {
  const double res = 0.05;
  core::OccupancyGrid g(static_cast<int>((x1 - x0) / res), static_cast<int>((y1 - y0) / res), res, {x0, y0, 0.0},
                        core::OccupancyGrid::kFree);
  for (const auto& s : world) {
    const double len = std::hypot(s.x1 - s.x0, s.y1 - s.y0);
    for (double u = 0; u <= len; u += res / 4) {
      int cx, cy;
      g.worldToCell(s.x0 + (s.x1 - s.x0) * u / len, s.y0 + (s.y1 - s.y0) * u / len, &cx, &cy);
      if (g.inside(cx, cy)) g.at(cx, cy) = core::OccupancyGrid::kOccupied;
    }
  }
  return g;
}

TEST(Amcl, ConvergesOnSyntheticMapFromOffsetStart) {
  const auto world = test::roomWorld();
  Amcl amcl(rasterize(world, -5, -4, 5, 4), AmclParams{}, 11);
  core::Pose2 truth{-2.5, -2.0, 0.3};
  amcl.initialize({truth.x + 0.4, truth.y - 0.3, truth.yaw + 0.15});  // 0.5 m / 0.15 rad off
  core::RandomStream noise(5, "amcl_test_odom");
  core::Pose2 odom{};
  double err = 1e9, yaw_err = 1e9;
  for (int k = 0; k < 60; ++k) {
    core::Pose2 d{0.05, 0.0, 0.01};
    truth = truth.compose(d);
    d.x *= 1.0 + noise.normal(0, 0.05);
    d.yaw += noise.normal(0, 0.005);
    odom = odom.compose(d);
    amcl.update(odom, test::castScan(world, truth));
    err = std::hypot(amcl.estimate().x - truth.x, amcl.estimate().y - truth.y);
    yaw_err = std::abs(core::angleDiff(amcl.estimate().yaw, truth.yaw));
  }
  EXPECT_LT(err, 0.05);
  EXPECT_LT(yaw_err, 0.02);
  EXPECT_LT(amcl.covariance()(0, 0), 0.01);  // the cloud has collapsed
  EXPECT_GE(amcl.particleCount(), AmclParams{}.min_particles);
  EXPECT_LT(amcl.particleCount(), AmclParams{}.max_particles);  // KLD shrank the set
  EXPECT_NEAR(amcl.fieldDistance(0.0, 2.0), 1.0, 0.1);          // 1 m below the top wall
}

TEST(Amcl, DeterministicForASeed) {
  const auto world = test::roomWorld();
  auto run = [&](std::uint64_t seed) {
    Amcl a(rasterize(world, -5, -4, 5, 4), AmclParams{}, seed);
    a.initialize({0.2, 0.1, 0.05});
    a.update({}, test::castScan(world, {0, 0, 0}));
    return a.estimate();
  };
  const auto a = run(1), b = run(1);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.yaw, b.yaw);
}

}  // namespace
}  // namespace carbench::slam

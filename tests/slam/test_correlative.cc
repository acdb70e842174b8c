// Correlative scan matching: the branch-and-bound search returns the window's best pose (the same
// as scoring every pose), recovers offsets ICP cannot start from, and prunes below min_score.
#include <cmath>

#include <gtest/gtest.h>

#include "slam/correlative_matcher.h"
#include "synthetic_scans.h"

namespace carbench::slam {
namespace {

Points2 roomScan(const core::Pose2& pose) {
  ScanFilterParams f;
  return scanToPoints(test::castScan(test::roomWorld(), pose), f);
}

TEST(Correlative, RecoversAnOffsetBeyondIcpsBasin) {
  const core::Pose2 a{0.0, 0.0, 0.0}, b{0.25, -0.2, 0.3};  // 0.32 m and 17 degrees apart
  const CorrelativeGrid grid(roomScan(a), CorrelativeParams{}, 3);
  const auto r = grid.match(roomScan(b), {}, {0.3, 0.35});
  const core::Pose2 truth = a.between(b);
  EXPECT_NEAR(r.pose.x, truth.x, 0.05);
  EXPECT_NEAR(r.pose.y, truth.y, 0.05);
  EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.02);
  EXPECT_GT(r.score, 0.8);
  EXPECT_TRUE(r.found);
}

TEST(Correlative, BranchAndBoundEqualsExhaustiveSearch) {
  const Points2 target = roomScan({0.0, 0.0, 0.0});
  const Points2 source = roomScan({0.12, 0.07, -0.05});
  CorrelativeParams p;
  const SearchWindow w{0.2, 0.1};
  const auto pruned = CorrelativeGrid(target, p, 3).match(source, {}, w);
  const auto flat = CorrelativeGrid(target, p, 0).match(source, {}, w);  // level 0 only: every pose scored
  EXPECT_DOUBLE_EQ(pruned.score, flat.score);
  EXPECT_DOUBLE_EQ(pruned.pose.x, flat.pose.x);
  EXPECT_DOUBLE_EQ(pruned.pose.y, flat.pose.y);
  EXPECT_DOUBLE_EQ(pruned.pose.yaw, flat.pose.yaw);
  EXPECT_LT(pruned.scored, flat.scored / 2);  // the bound did prune
  EXPECT_NEAR(CorrelativeGrid(target, p, 3).score(source, pruned.pose), pruned.score, 0.05);
}

TEST(Correlative, BranchAndBoundEqualsExhaustiveSearchWithAPrior) {
  const Points2 target = roomScan({0.0, 0.0, 0.0});
  const Points2 source = roomScan({0.12, 0.07, -0.05});
  CorrelativeParams p;
  p.translation_cost_per_m = 1.0;
  p.rotation_cost_per_rad = 1.0;
  const SearchWindow w{0.2, 0.1};
  const core::Pose2 guess{0.05, 0.02, 0.0};
  const auto pruned = CorrelativeGrid(target, p, 3).match(source, guess, w);
  const auto flat = CorrelativeGrid(target, p, 0).match(source, guess, w);
  EXPECT_DOUBLE_EQ(pruned.score, flat.score);
  EXPECT_DOUBLE_EQ(pruned.pose.x, flat.pose.x);
  EXPECT_DOUBLE_EQ(pruned.pose.y, flat.pose.y);
  EXPECT_DOUBLE_EQ(pruned.pose.yaw, flat.pose.yaw);
  EXPECT_LT(pruned.scored, flat.scored / 2);
}

// Two long parallel walls: along the corridor every offset scores the same, so without a prior
// the match may land anywhere in the window; with one it stays at the guess.
TEST(Correlative, APriorKeepsTheGuessAlongACorridor) {
  Points2 walls, seen;
  for (int i = -400; i <= 400; ++i) {
    const double x = 0.025 * i;
    walls.push_back({x, 1.0});
    walls.push_back({x, -1.0});
    if (std::abs(x) <= 3.0) {
      seen.push_back({x, 1.0});
      seen.push_back({x, -1.0});
    }
  }
  const core::Pose2 guess{0.17, 0.0, 0.0};
  const SearchWindow w{0.3, 0.05};
  CorrelativeParams flat;
  const auto free = CorrelativeGrid(walls, flat, 3).match(seen, guess, w);
  EXPECT_GT(std::abs(free.pose.x - guess.x), 0.1);  // the tie went to the window's first pose
  CorrelativeParams prior = flat;
  prior.translation_cost_per_m = 1.0;
  prior.rotation_cost_per_rad = 1.0;
  const auto held = CorrelativeGrid(walls, prior, 3).match(seen, guess, w);
  EXPECT_NEAR(held.pose.x, guess.x, 1e-9);
  EXPECT_NEAR(held.pose.y, guess.y, 0.05);
  EXPECT_NEAR(held.pose.yaw, 0.0, 1e-9);
}

TEST(Correlative, NothingAboveMinScoreReturnsTheGuessWithZero) {
  const CorrelativeGrid grid(roomScan({0.0, 0.0, 0.0}), CorrelativeParams{}, 2);
  const Points2 far = {{50.0, 50.0}, {51.0, 50.0}, {52.0, 50.0}};
  const core::Pose2 guess{1.0, 2.0, 0.5};
  const auto r = grid.match(far, guess, {0.2, 0.1}, 0.5);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_EQ(r.pose.x, guess.x);
  EXPECT_EQ(r.pose.yaw, guess.yaw);
}

}  // namespace
}  // namespace carbench::slam

#include <cmath>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/files.h"
#include "slam/trajectory_metrics.h"
#include "support/config_error.h"

namespace carbench::slam {
namespace {

TEST(Relations, HandMadeErrors) {
  // Estimate: straight line at 1 m/s. Relations: the true motion differs by known amounts.
  std::vector<StampedPose> traj;
  for (int i = 0; i <= 10; ++i) traj.push_back({static_cast<double>(i), {static_cast<double>(i), 0.0, 0.0}});
  std::vector<Relation> rel = {
      {0.0, 1.0, {1.0, 0.0, 0.0}},    // exact: error 0
      {2.0, 4.0, {2.0, 0.3, 0.0}},    // 0.3 m lateral
      {5.0, 6.0, {1.0, 0.0, 0.1}},    // 0.1 rad
      {9.5, 20.0, {1.0, 0.0, 0.0}},   // outside the trajectory: skipped
  };
  const RelationError e = evaluateRelations(traj, rel);
  EXPECT_EQ(e.used, 3);
  EXPECT_EQ(e.skipped, 1);
  const double t3 = 0.0;  // same translation, only the yaw differs
  EXPECT_NEAR(e.trans_mean_m, (0.0 + 0.3 + t3) / 3.0, 1e-9);
  EXPECT_NEAR(e.rot_mean_rad, 0.1 / 3.0, 1e-9);
  const double m = (0.0 + 0.3 + t3) / 3.0;
  EXPECT_NEAR(e.trans_std_m, std::sqrt(((0 - m) * (0 - m) + (0.3 - m) * (0.3 - m) + (t3 - m) * (t3 - m)) / 3.0), 1e-9);
}

TEST(Relations, InterpolatesBetweenPoses) {
  std::vector<StampedPose> traj = {{0.0, {0, 0, 3.0}}, {1.0, {1, 2, -3.0}}};
  core::Pose2 p;
  ASSERT_TRUE(interpolatePose(traj, 0.5, &p));
  EXPECT_NEAR(p.x, 0.5, 1e-12);
  EXPECT_NEAR(std::abs(p.yaw), core::kPi, 1e-9);  // across the seam, not through zero
  EXPECT_FALSE(interpolatePose(traj, 1.5, &p));
}

TEST(Relations, FromTruthGiveZeroErrorOnTruthAndCatchDrift) {
  std::vector<StampedPose> truth, drift;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.1 * i;
    const core::Pose2 p{std::cos(t) * 3, std::sin(t) * 3, core::wrapAngle(t + core::kPi / 2)};
    truth.push_back({t, p});
    drift.push_back({t, {p.x * 1.01, p.y * 1.01, p.yaw}});
  }
  const auto rel = relationsFromTruth(truth, 5, 10);
  EXPECT_NEAR(evaluateRelations(truth, rel).trans_mean_m, 0.0, 1e-9);
  EXPECT_GT(evaluateRelations(drift, rel).trans_mean_m, 0.005);
}

TEST(Loops, FileRoundTripAndMalformedLineNamed) {
  const std::vector<LoopRecord> loops = {{10.25, 95.5, {1.5, -0.25, 3.1}, 0.03, true}, {11.0, 96.0, {0.0, 0.5, -0.2}, 0.05, false}};
  const std::string file = ::testing::TempDir() + "/loops.tsv";
  core::writeFileAtomic(file, formatLoops(loops));
  const auto back = readLoops(file);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].t_to, 95.5);
  EXPECT_NEAR(back[0].measurement.yaw, 3.1, 1e-9);
  EXPECT_TRUE(back[0].scan_context);
  EXPECT_FALSE(back[1].scan_context);
  EXPECT_DOUBLE_EQ(back[1].rmse_m, 0.05);
  core::writeFileAtomic(file, formatLoops(loops) + "12 13 0 0 0\n");
  const std::string e = test_support::errorOf([&] { readLoops(file); });
  EXPECT_NE(e.find("loops.tsv:4: expected 7 numbers"), std::string::npos) << e;
}

TEST(TrajectoryMetrics, AteAfterAlignmentAndRpe) {
  std::vector<core::Pose2> truth, est;
  const core::Pose2 T{2.0, -1.0, 0.7};
  for (int i = 0; i < 50; ++i) {
    const core::Pose2 p{0.1 * i, std::sin(0.1 * i), 0.0};
    truth.push_back(p);
    est.push_back(T.compose(p));
  }
  EXPECT_NEAR(ateRmse(est, truth), 0.0, 1e-9);  // a rigid offset is aligned away
  est[10].x += 0.5;
  EXPECT_GT(ateRmse(est, truth), 0.01);
  EXPECT_GT(relativePoseError(est, truth, 1.0).trans_rmse_m, 0.0);
}

}  // namespace
}  // namespace carbench::slam

#include <cmath>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "slam/reference_relations.h"

namespace carbench::slam {
namespace {

// A smooth path: the true pose at time t.
core::Pose2 truthAt(double t) { return {2.0 * std::cos(0.3 * t), 1.5 * std::sin(0.3 * t), core::wrapAngle(0.3 * t + 1.0)}; }

CarmenScan scan(double ipc, double logger, float first_range, const core::Pose2& pose) {
  CarmenScan s;
  s.scan.stamp = ipc;
  s.logger_stamp = logger;
  s.scan.ranges = {first_range, 2.0f, 3.5f};
  s.laser_pose = pose;
  return s;
}

// Raw log: 10 scans at ipc 1000 + i, logger stamps i (relative), distinct ranges, raw poses.
CarmenLog rawLog() {
  CarmenLog log;
  for (int i = 0; i < 10; ++i) log.scans.push_back(scan(1000.0 + i, i, 1.0f + 0.25f * i, {}));
  return log;
}

TEST(ReferenceMatch, ByLoggerStampWithinTolerance) {
  CarmenLog ref;
  for (int i : {1, 3, 5, 7}) ref.scans.push_back(scan(0.0, i + 0.004, 1.0f + 0.25f * i, truthAt(i)));
  ref.scans.push_back(scan(0.0, 8.02, 9.0f, truthAt(8)));  // 20 ms off and unknown ranges
  const ReferenceMatch m = matchReference(rawLog(), ref);
  EXPECT_EQ(m.method, MatchMethod::kLoggerStamp);
  EXPECT_EQ(m.reference_scans, 5);
  EXPECT_EQ(m.matched, 4);
  EXPECT_EQ(m.unmatched, 1);
  EXPECT_EQ(m.stamp_range_mismatches, 0);
  ASSERT_EQ(m.poses.size(), 4u);
  EXPECT_DOUBLE_EQ(m.poses[1].t, 1003.0);  // the raw scan's ipc stamp, the trajectory's time
  EXPECT_DOUBLE_EQ(m.poses[1].pose.x, truthAt(3).x);
}

TEST(ReferenceMatch, ByRangesWhenStampsDoNotAgree) {
  CarmenLog ref;
  for (int i : {0, 2, 9}) ref.scans.push_back(scan(1.13486e9, 1.13486e9, 1.0f + 0.25f * i, truthAt(i)));
  ref.scans.push_back(scan(1.13486e9, 1.13486e9, 0.5f, truthAt(4)));  // ranges found nowhere
  const ReferenceMatch m = matchReference(rawLog(), ref);
  EXPECT_EQ(m.method, MatchMethod::kRanges);
  EXPECT_EQ(m.matched_by_stamp, 0);
  EXPECT_EQ(m.matched_by_ranges, 3);
  EXPECT_EQ(m.matched, 3);
  EXPECT_EQ(m.unmatched, 1);
  ASSERT_EQ(m.poses.size(), 3u);
  EXPECT_DOUBLE_EQ(m.poses[2].t, 1009.0);
  EXPECT_EQ(matchMethodName(m.method), "ranges");
}

TEST(ReferenceMatch, IdenticalRangesGoToDistinctRawScans) {
  CarmenLog raw = rawLog();
  raw.scans[4].scan.ranges = raw.scans[3].scan.ranges;  // the robot stood still
  CarmenLog ref;
  ref.scans.push_back(scan(0.0, 1e9, 1.75f, truthAt(3)));
  ref.scans.push_back(scan(0.0, 1e9, 1.75f, truthAt(4)));
  const ReferenceMatch m = matchReference(raw, ref);
  ASSERT_EQ(m.matched, 2);
  EXPECT_DOUBLE_EQ(m.poses[0].t, 1003.0);
  EXPECT_DOUBLE_EQ(m.poses[1].t, 1004.0);
}

std::vector<StampedPose> referenceEvery(double dt, int n) {
  std::vector<StampedPose> out;
  for (int i = 0; i < n; ++i) out.push_back({i * dt, truthAt(i * dt)});
  return out;
}

TEST(ReferenceRelations, TrajectoryEqualToTheReferenceHasZeroError) {
  const auto ref = referenceEvery(1.0, 30);
  const auto traj = referenceEvery(0.5, 59);  // the same path, sampled twice as often
  const auto local = localRelations(ref);
  const auto global = globalRelations(ref, 100);
  ASSERT_EQ(local.size(), 29u);
  ASSERT_EQ(global.size(), 100u);
  for (const auto& rels : {local, global}) {
    const RelationError e = evaluateRelations(traj, rels);
    EXPECT_EQ(e.used, static_cast<int>(rels.size()));
    EXPECT_NEAR(e.trans_mean_m, 0.0, 1e-9);
    EXPECT_NEAR(e.rot_mean_rad, 0.0, 1e-9);
  }
}

TEST(ReferenceRelations, AKnownJumpShowsInTheRelationsThatSpanIt) {
  // The estimate jumps 0.1 m in x between reference poses 9 and 10 and is exact otherwise.
  const auto ref = referenceEvery(1.0, 20);
  auto traj = ref;
  for (std::size_t i = 10; i < traj.size(); ++i) traj[i].pose.x += 0.1;
  const RelationError local = evaluateRelations(traj, localRelations(ref));
  EXPECT_EQ(local.used, 19);
  EXPECT_NEAR(local.trans_mean_m, 0.1 / 19.0, 1e-9);
  EXPECT_NEAR(local.rot_mean_rad, 0.0, 1e-9);
  const auto global = globalRelations(ref, 60);
  int spanning = 0;
  for (const auto& r : global) spanning += (r.t1 < 9.5 && r.t2 > 9.5) ? 1 : 0;
  ASSERT_GT(spanning, 0);
  EXPECT_NEAR(evaluateRelations(traj, global).trans_mean_m, 0.1 * spanning / 60.0, 1e-9);
}

TEST(ReferenceRelations, GlobalPairsAreDistinctAndSeeded) {
  const auto ref = referenceEvery(1.0, 50);
  const auto a = globalRelations(ref, 300, 7), b = globalRelations(ref, 300, 7), c = globalRelations(ref, 300, 8);
  ASSERT_EQ(a.size(), 300u);
  std::set<std::pair<double, double>> pairs;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT(a[k].t1, a[k].t2);
    EXPECT_EQ(a[k].t1, b[k].t1);
    EXPECT_EQ(a[k].t2, b[k].t2);
    pairs.insert({a[k].t1, a[k].t2});
  }
  EXPECT_EQ(pairs.size(), 300u);
  bool differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) differs = differs || a[k].t1 != c[k].t1 || a[k].t2 != c[k].t2;
  EXPECT_TRUE(differs);
  EXPECT_EQ(globalRelations(referenceEvery(1.0, 5), 2000).size(), 10u);  // every pair of 5
}

TEST(LoopPrecision, CountsCorrectWrongAndSkipped) {
  const auto ref = referenceEvery(1.0, 11);  // reference poses at whole seconds only
  // The estimate is the truth moved by a rigid transform, sampled every 0.5 s: its relative motions
  // are exact, so a stamp between reference scans is chained correctly.
  const core::Pose2 T{5.0, -3.0, 0.8};
  std::vector<StampedPose> traj;
  for (int i = 0; i <= 20; ++i) traj.push_back({0.5 * i, T.compose(truthAt(0.5 * i))});
  const core::Pose2 good = truthAt(2.0).between(truthAt(8.0));
  const core::Pose2 chained = truthAt(1.0).between(truthAt(4.5));
  const core::Pose2 off{good.x + 0.3, good.y, good.yaw};
  const core::Pose2 turned{good.x, good.y, good.yaw + core::degToRad(3.0)};
  const std::vector<LoopRecord> loops = {
      {2.0, 8.0, good, 0.01, true},  {1.0, 4.5, chained, 0.01, false}, {2.0, 8.0, off, 0.01, false},
      {2.0, 8.0, turned, 0.01, true}, {2.0, 40.0, good, 0.01, false}};
  const LoopPrecision p = evaluateLoops(loops, ref, traj);
  EXPECT_EQ(p.correct, 2);
  EXPECT_EQ(p.wrong, 2);
  EXPECT_EQ(p.skipped, 1);  // t = 40 s: no reference pose within 2 s
  EXPECT_NEAR(p.precision(), 0.5, 1e-12);
  EXPECT_NEAR(p.trans_mean_m, 0.3 / 4.0, 1e-9);
  LoopPrecisionOptions loose;
  loose.max_trans_m = 0.5;
  loose.max_rot_rad = core::degToRad(5.0);
  EXPECT_EQ(evaluateLoops(loops, ref, traj, loose).correct, 4);
}

}  // namespace
}  // namespace carbench::slam

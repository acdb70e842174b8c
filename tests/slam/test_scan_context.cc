#include <cmath>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "slam/scan_context.h"
#include "slam/synthetic_scans.h"

namespace carbench::slam {
namespace {

TEST(ScanContext, RotationBySectorsMatchesWithThatShift) {
  const auto world = test::roomWorld();
  ScanContextParams p;
  ScanFilterParams f;
  const core::Pose2 at{0.5, 0.3, 0.0};
  const ScanContext base = makeScanContext(scanToPoints(test::castScan(world, at), f), p);
  for (int k : {0, 1, 7, 30, 59}) {
    // Rotate the points by +k sectors (the sensor yawed by -k sectors).
    const Points2 pts = transformPoints(scanToPoints(test::castScan(world, at), f), {0, 0, 2 * core::kPi * k / p.sectors});
    const ScanContext q = makeScanContext(pts, p);
    int shift = -1;
    const double d = scanContextDistance(q, base, p.shift_window, &shift);
    EXPECT_EQ(shift, k);
    EXPECT_LT(d, 0.15);
    EXPECT_NEAR((q.ring_key - base.ring_key).norm(), 0.0, 0.1);  // the ring key is rotation invariant
  }
}

TEST(ScanContext, DatabaseFindsRevisitAndHonoursTimeGap) {
  const auto world = test::roomWorld();
  ScanContextParams p;
  p.rebuild_every = 5;
  ScanFilterParams f;
  ScanContextDatabase db(p);
  const core::Pose2 poses[] = {{-3, -2, 0}, {-2, 2, 1}, {0, 0, 2}, {3, 2, -1}, {3, -2, 0.5}, {-3, 0, 3}, {1, 2, 0}};
  for (int i = 0; i < 7; ++i) db.add(i, i * 10.0, makeScanContext(scanToPoints(test::castScan(world, poses[i]), f), p));
  const ScanContext q = makeScanContext(scanToPoints(test::castScan(world, {0.05, 0.02, 2.3}), f), p);
  const auto found = db.query(q, 100.0, 1);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 2);
  EXPECT_NEAR(found[0].yaw_rad, 0.3, 2 * core::kPi / p.sectors);
  EXPECT_TRUE(db.query(q, 22.0, 1).empty() || db.query(q, 22.0, 1)[0].id != 2);  // too young at t = 22 s
}

}  // namespace
}  // namespace carbench::slam

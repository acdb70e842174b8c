#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/se2.h"

namespace carbench::core {
namespace {

TEST(Angles, WrapIntoHalfOpenRange) {
  EXPECT_NEAR(wrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 1e-15);
  EXPECT_NEAR(wrapAngle(0.3 + 20 * kPi), 0.3, 1e-12);
}

TEST(Angles, DifferenceAcrossTheSeam) {
  // 179 deg to -179 deg is a 2 deg turn, not 358.
  EXPECT_NEAR(angleDiff(degToRad(-179), degToRad(179)), degToRad(2), 1e-12);
  EXPECT_NEAR(angleDiff(degToRad(179), degToRad(-179)), degToRad(-2), 1e-12);
}

TEST(Pose2, ComposeAndInverse) {
  const Pose2 a{1.0, 2.0, kPi / 2};
  const Pose2 b{0.5, 0.0, 0.1};
  const Pose2 ab = a.compose(b);
  EXPECT_NEAR(ab.x, 1.0, 1e-12);
  EXPECT_NEAR(ab.y, 2.5, 1e-12);
  EXPECT_NEAR(ab.yaw, kPi / 2 + 0.1, 1e-12);
  const Pose2 back = a.between(ab);
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(back.yaw, b.yaw, 1e-12);
  const Pose2 id = a.compose(a.inverse());
  EXPECT_NEAR(id.x, 0, 1e-12);
  EXPECT_NEAR(id.y, 0, 1e-12);
  EXPECT_NEAR(id.yaw, 0, 1e-12);
}

}  // namespace
}  // namespace carbench::core

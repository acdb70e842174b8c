#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/random.h"

namespace carbench::core {
namespace {

TEST(RandomStream, SameSeedAndNameSameSequence) {
  RandomStream a(42, "imu"), b(42, "imu");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.nextU64(), b.nextU64());
}

TEST(RandomStream, NamesAndSeedsSeparateStreams) {
  RandomStream a(42, "imu"), b(42, "lidar"), c(43, "imu");
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.nextU64();
    same_ab += x == b.nextU64();
    same_ac += x == c.nextU64();
  }
  EXPECT_EQ(same_ab, 0);
  EXPECT_EQ(same_ac, 0);
}

TEST(RandomStream, PinnedValuesDoNotChangeBetweenVersions) {
  // A run is a function of its seed: changing the generator would silently change every
  // result, so the first values are pinned.
  RandomStream r(1, "pinned");
  const double u = r.uniform();
  RandomStream r2(1, "pinned");
  EXPECT_EQ(u, r2.uniform());
  EXPECT_GE(u, 0.0);
  EXPECT_LT(u, 1.0);
  EXPECT_EQ(r.nextU64(), 7378167066768006418ULL);
  EXPECT_EQ(hashName(""), 0xcbf29ce484222325ULL);
}

TEST(RandomStream, NormalMomentsAndUniformRange) {
  RandomStream r(7, "moments");
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal(1.0, 2.0);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(sd, 2.0, 0.02);
  int hits = 0;
  for (int i = 0; i < n; ++i) hits += r.bernoulli(0.1);
  EXPECT_NEAR(hits / double(n), 0.1, 0.003);
}

}  // namespace
}  // namespace carbench::core

#include "posecast/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace posecast {
namespace {

TEST(RngTest, SameSeedSameSequenceOtherSeedOther) {
  Rng a(42), b(42), c(43);
  int same_as_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    same_as_c += x == c.NextU64();
  }
  EXPECT_EQ(same_as_c, 0);
}

TEST(RngTest, StreamsDiffer) {
  EXPECT_NE(Rng::Stream(1, 0, 0).NextU64(), Rng::Stream(1, 1, 0).NextU64());
  EXPECT_NE(Rng::Stream(1, 0, 1).NextU64(), Rng::Stream(1, 1, 0).NextU64());
  EXPECT_EQ(Rng::Stream(1, 5, 7).NextU64(), Rng::Stream(1, 5, 7).NextU64());
}

TEST(RngTest, UniformAndNormalMoments) {
  Rng rng(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = rng.Normal(1.5, 0.2);
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  const double mean = sn / n;
  EXPECT_NEAR(mean, 1.5, 0.003);
  EXPECT_NEAR(std::sqrt(sn2 / n - mean * mean), 0.2, 0.003);
}

TEST(RngTest, UniformIntCoversRangeEvenly) {
  Rng rng(3);
  std::vector<int> counts(6, 0);
  for (int i = 0; i < 60000; ++i) ++counts[rng.UniformInt(6)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

}  // namespace
}  // namespace posecast

// The "no person found" check of an estimate: too few points, or a cloud no person fits.
#include <gtest/gtest.h>

#include <random>

#include "posecast/estimators/preprocessing.h"

namespace posecast {
namespace {

// n points uniform in a box of size (w, d, h) standing on the floor 3 m in front
PointCloud Box(int n, double w, double d, double h, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  PointCloud c;
  c.points.resize(3, n);
  for (int i = 0; i < n; ++i)
    c.points.col(i) << static_cast<float>(w * u(rng)), 3.f + static_cast<float>(d * u(rng)),
        static_cast<float>(h * u(rng));
  return c;
}

TEST(PersonCheckTest, SummaryIsTheRobustExtent) {
  PointCloud c = Box(1000, 0.5, 0.3, 1.7);
  // 1 % stray points 10 m away do not move the 2nd-98th percentiles
  const int n = c.size();
  c.points.conservativeResize(3, n + 10);
  for (int i = 0; i < 10; ++i) c.points.col(n + i) << 10.f, 13.f, 10.f;
  const CloudSummary s = SummariseCloud(c);
  EXPECT_EQ(s.points, 1010);
  EXPECT_NEAR(s.high.z() - s.low.z(), 1.7 * 0.96, 0.05);
  EXPECT_NEAR(s.high.x() - s.low.x(), 0.5 * 0.96, 0.03);
  EXPECT_NEAR(s.low.y(), 3.0, 0.02);
  EXPECT_TRUE(CheckPersonCloud(s).ok()) << CheckPersonCloud(s).ToString();
  EXPECT_EQ(SummariseCloud(PointCloud{}).points, 0);
}

TEST(PersonCheckTest, EmptySparseAndSpreadCloudsHoldNoPerson) {
  for (int n : {0, 1, kMinPersonPoints - 1}) {
    const Status s = CheckPersonCloud(SummariseCloud(Box(n, 0.5, 0.3, 1.7)));
    EXPECT_EQ(s.code(), StatusCode::kNoPerson) << n;
    EXPECT_NE(s.message().find("no person found"), std::string::npos);
    EXPECT_NE(s.message().find(std::to_string(n) + " points"), std::string::npos) << s.message();
  }
  EXPECT_TRUE(CheckPersonCloud(SummariseCloud(Box(kMinPersonPoints, 0.5, 0.3, 1.7))).ok());
  // a frustum of noise, a wall, a tall pole
  for (const auto& [w, d, h] : {std::make_tuple(3.5, 4.0, 2.5), std::make_tuple(5.0, 0.1, 2.0),
                                std::make_tuple(0.3, 0.3, 3.5)}) {
    const Status s = CheckPersonCloud(SummariseCloud(Box(2000, w, d, h)));
    EXPECT_EQ(s.code(), StatusCode::kNoPerson) << w << " " << d << " " << h;
    EXPECT_NE(s.message().find("more than a person's"), std::string::npos) << s.message();
  }
  // arms spread while jumping still fit
  EXPECT_TRUE(CheckPersonCloud(SummariseCloud(Box(2000, 1.9, 0.6, 2.3))).ok());
}

}  // namespace
}  // namespace posecast

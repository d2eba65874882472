#include "posecast/estimators/preprocessing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

// a noisy 0.6 x 0.6 m plane patch plus uniformly scattered outliers; pixel_index = column
PointCloud NoisyPatch(uint64_t seed, int inliers, int outliers) {
  Rng rng(seed);
  PointCloud c;
  c.points.resize(3, inliers + outliers);
  for (int i = 0; i < inliers + outliers; ++i) {
    if (i < inliers) {
      c.points.col(i) << rng.Uniform(-0.3, 0.3), rng.Normal(0, 0.003), rng.Uniform(0.7, 1.3);
    } else {
      c.points.col(i) << rng.Uniform(-0.4, 0.4), rng.Uniform(-0.3, 0.3), rng.Uniform(0.6, 1.4);
    }
    c.pixel_index.push_back(i);
  }
  return c;
}

std::set<int> Kept(const PointCloud& c) { return {c.pixel_index.begin(), c.pixel_index.end()}; }

TEST(CropToRegion, KeepsPointsInsideTheInclusiveBox) {
  PointCloud c;
  c.points.resize(3, 4);
  c.points.col(0) << 0, 0, 0;
  c.points.col(1) << 1, 1, 1;
  c.points.col(2) << 1.01f, 0, 0;
  c.points.col(3) << 0.5f, 0.5f, -0.1f;
  c.pixel_index = {0, 1, 2, 3};
  const PointCloud out =
      CropToRegion(c, WorldBox{Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()});
  EXPECT_EQ(Kept(out), (std::set<int>{0, 1}));
}

// PCL's filter and the brute-force Eq. (2.3)-(2.4) agree, up to points whose Z lies within
// float rounding of the threshold.
void ExpectMatchesBruteForce(OutlierRule rule) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const PointCloud c = NoisyPatch(seed, 500 + 40 * seed, 30 + 5 * seed);
    OutlierRemovalParams p;
    p.rule = rule;
    auto fast = RemoveOutliers(c, p);
    auto slow = RemoveOutliersBruteForce(c, p);
    ASSERT_TRUE(fast.ok() && slow.ok());
    const std::vector<double> d = MeanNeighbourDistancesBruteForce(c, p.mean_k);
    double sum = 0, sq = 0;
    for (double x : d) sum += x, sq += x * x;
    const double n = d.size(), mean = sum / n, sigma = std::sqrt((sq - sum * sum / n) / (n - 1));
    const std::set<int> a = Kept(*fast), b = Kept(*slow);
    int mismatches = 0;
    for (int i = 0; i < c.size(); ++i) {
      if (a.count(i) == b.count(i)) continue;
      ++mismatches;
      const double z = (d[i] - mean) / sigma;
      EXPECT_NEAR(std::abs(z), p.stddev_mult, 1e-4) << "seed " << seed << " point " << i;
    }
    EXPECT_LE(mismatches, 1) << "seed " << seed;
    // the kept points are in input order
    for (int i = 1; i < fast->size(); ++i)
      EXPECT_LT(fast->pixel_index[i - 1], fast->pixel_index[i]);
  }
}

TEST(RemoveOutliers, UpperTailMatchesBruteForce) {
  ExpectMatchesBruteForce(OutlierRule::kUpperTail);
}
TEST(RemoveOutliers, TwoSidedMatchesBruteForce) { ExpectMatchesBruteForce(OutlierRule::kTwoSided); }

TEST(RemoveOutliers, RemovesMostScatteredPointsAndFewSurfacePoints) {
  const int inliers = 800, outliers = 40;
  const PointCloud c = NoisyPatch(7, inliers, outliers);
  auto out = RemoveOutliers(c, OutlierRemovalParams{});
  ASSERT_TRUE(out.ok());
  int kept_in = 0, kept_out = 0;
  for (int i : out->pixel_index) (i < inliers ? kept_in : kept_out)++;
  EXPECT_LE(kept_out, outliers / 4);
  EXPECT_GE(kept_in, inliers * 8 / 10);
  // on a surface without outliers the literal two-sided rule also drops the densest points
  const PointCloud surface = NoisyPatch(8, inliers, 0);
  OutlierRemovalParams two;
  two.rule = OutlierRule::kTwoSided;
  auto upper = RemoveOutliers(surface, OutlierRemovalParams{});
  auto both = RemoveOutliers(surface, two);
  ASSERT_TRUE(upper.ok() && both.ok());
  EXPECT_LT(both->size(), upper->size() - inliers / 20);
}

TEST(RemoveOutliers, SmallCloudsPassAndBadParamsNameTheKey) {
  const PointCloud c = NoisyPatch(3, 40, 0);
  auto out = RemoveOutliers(c, OutlierRemovalParams{});
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->size(), 40);
  OutlierRemovalParams bad;
  bad.mean_k = 0;
  EXPECT_NE(RemoveOutliers(c, bad).status().message().find("'outlier_k'"), std::string::npos);
  bad.mean_k = 5;
  bad.stddev_mult = -1;
  EXPECT_NE(RemoveOutliers(c, bad).status().message().find("'outlier_sigma'"), std::string::npos);
}

TEST(Preprocess, CropsThenFilters) {
  PointCloud c = NoisyPatch(11, 600, 30);
  PreprocessParams p;
  p.region = WorldBox{Eigen::Vector3f(-1, -1, 1.0f), Eigen::Vector3f(1, 1, 2)};
  auto out = Preprocess(c, p);
  ASSERT_TRUE(out.ok());
  for (int i = 0; i < out->size(); ++i) EXPECT_GE(out->points(2, i), 1.0f);
  auto expected = RemoveOutliers(CropToRegion(c, *p.region), p.outliers);
  ASSERT_TRUE(expected.ok());
  EXPECT_EQ(Kept(*out), Kept(*expected));
  p.region = WorldBox{Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 1)};
  EXPECT_NE(Preprocess(c, p).status().message().find("'region'"), std::string::npos);
}

}  // namespace
}  // namespace posecast

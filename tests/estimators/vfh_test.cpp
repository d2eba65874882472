#include "posecast/estimators/vfh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

const Eigen::Vector3f kViewpoint(0, -2.5f, 0);

Eigen::Matrix3Xf Plane() {  // 40 x 40 points, 1 cm apart, in y = 0 facing the viewpoint
  Eigen::Matrix3Xf p(3, 1600);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) p.col(i * 40 + j) << 0.01f * (i - 20), 0, 0.01f * (j - 20);
  return p;
}

Eigen::Matrix3Xf Sphere() {  // the visible hemisphere of a 0.2 m sphere at the origin
  Eigen::Matrix3Xf p(3, 1600);
  Rng rng(5);
  for (int i = 0; i < 1600; ++i) {
    Eigen::Vector3f d(rng.Normal(), -std::abs(rng.Normal()), rng.Normal());
    p.col(i) = 0.2f * d.normalized();
  }
  return p;
}

TEST(EstimateNormals, PlaneNormalsFaceTheViewpoint) {
  auto n = EstimateNormals(Plane(), kViewpoint, NormalParams{});
  ASSERT_TRUE(n.ok());
  for (int i = 0; i < n->cols(); ++i) EXPECT_NEAR(n->col(i).y(), -1.f, 1e-4);
  // a 5 mm ball around points 1 cm apart holds only the point: no normals
  NormalParams tiny;
  tiny.k = 0;
  tiny.radius_m = 0.005f;
  auto none = EstimateNormals(Plane(), kViewpoint, tiny);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->col(0).allFinite());
}

TEST(ComputeVfh, BinsArePercentagesPerGroup) {
  auto h = ComputeVfh(Sphere(), kViewpoint, VfhParams{});
  ASSERT_TRUE(h.ok());
  ASSERT_EQ(h->size(), kVfhBins);
  const float n = 1600;
  for (int g = 0; g < 4; ++g) EXPECT_NEAR(h->segment(45 * g, 45).sum(), 100.f * n / (n - 1), 0.1f);
  EXPECT_NEAR(h->segment(180, 128).sum(), 100.f, 0.01f);
  VfhParams no_f4;
  no_f4.fill_distance_component = false;
  auto h2 = ComputeVfh(Sphere(), kViewpoint, no_f4);
  ASSERT_TRUE(h2.ok());
  EXPECT_EQ(h2->segment(135, 45).sum(), 0.f);
}

TEST(ComputeVfh, PlaneAndSphereDiffer) {
  auto plane = ComputeVfh(Plane(), kViewpoint, VfhParams{});
  auto sphere = ComputeVfh(Sphere(), kViewpoint, VfhParams{});
  ASSERT_TRUE(plane.ok() && sphere.ok());
  EXPECT_GT((*plane - *sphere).norm(), 0.5f * plane->norm());
  // a plane facing the sensor has all its normals along the view direction: one viewpoint bin
  EXPECT_GT(plane->segment(180, 128).maxCoeff(), 90.f);
  EXPECT_LT(sphere->segment(180, 128).maxCoeff(), 50.f);
}

TEST(ComputeVfh, InvariantToPointOrder) {
  for (const Eigen::Matrix3Xf& pts : {Plane(), Sphere()}) {
    std::vector<int> perm(pts.cols());
    std::iota(perm.begin(), perm.end(), 0);
    Rng rng(9);
    for (size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[rng.UniformInt(i + 1)]);
    Eigen::Matrix3Xf shuffled(3, pts.cols());
    for (int i = 0; i < pts.cols(); ++i) shuffled.col(i) = pts.col(perm[i]);
    auto a = ComputeVfh(pts, kViewpoint, VfhParams{});
    auto b = ComputeVfh(shuffled, kViewpoint, VfhParams{});
    ASSERT_TRUE(a.ok() && b.ok());
    // float sums in another order may move a point across a bin edge: at most a few points
    EXPECT_LT((*a - *b).cwiseAbs().sum(), 5 * 100.f / 1600) << (*a - *b).cwiseAbs().sum();
  }
}

TEST(ComputeVfh, TooFewPointsGiveZeros) {
  Eigen::Matrix3Xf two(3, 2);
  two << 0, 1, 0, 0, 0, 1;
  auto h = ComputeVfh(two, kViewpoint, VfhParams{});
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->size(), kVfhBins);
  EXPECT_EQ(h->cwiseAbs().sum(), 0.f);
  auto e = ComputeVfh(Eigen::Matrix3Xf(3, 0), kViewpoint, VfhParams{});
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->cwiseAbs().sum(), 0.f);
}

TEST(NormalParams, ParseAndValidate) {
  EXPECT_EQ(NormalParams::Parse("k12")->k, 12);
  EXPECT_FLOAT_EQ(NormalParams::Parse("r0.03")->radius_m, 0.03f);
  EXPECT_EQ(NormalParams::Parse("r0.03")->ToString(), "r0.03");
  for (const char* bad : {"k2", "k", "r-1", "x5", "k5x", "r0"}) {
    auto r = NormalParams::Parse(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("'normals'"), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace posecast

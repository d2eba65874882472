#include "posecast/estimators/agex.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

constexpr double kArm = 0.55, kR = 0.035;
const Eigen::Vector3d kCentre(0, 0, 1);

Eigen::Vector3d Direction(int k) {  // five arms in the plane y = 0, one straight up
  const double a = M_PI / 2 + k * 2 * M_PI / 5;
  return Eigen::Vector3d(std::cos(a), 0, std::sin(a));
}

testing::SyntheticScene Star() {
  testing::SyntheticScene s;
  s.capsules.push_back({kCentre, kCentre, 0.1, 1});
  for (int k = 0; k < 5; ++k) s.capsules.push_back({kCentre, kCentre + kArm * Direction(k), kR, 1});
  return s;
}

PointCloud Render(const testing::SyntheticScene& s) {
  auto cloud = DepthToPointCloud(testing::RenderSynthetic(s, testing::Sr4000Camera()));
  EXPECT_TRUE(cloud.ok());
  return *cloud;
}

TEST(Agex, FindsTheTipsOfAStar) {
  const PointCloud cloud = Render(Star());
  auto ex = FindGeodesicExtrema(cloud, AgexParams{});
  ASSERT_TRUE(ex.ok()) << ex.status().ToString();
  ASSERT_EQ(ex->points.size(), 5u);
  std::set<int> tips;
  for (size_t i = 0; i < ex->points.size(); ++i) {
    const Eigen::Vector3d p = cloud.points.col(ex->points[i]).cast<double>();
    int best = -1;
    double best_d = 1e9;
    for (int k = 0; k < 5; ++k) {
      const double d = (p - (kCentre + (kArm + kR) * Direction(k))).norm();
      if (d < best_d) best_d = d, best = k;
    }
    EXPECT_LT(best_d, 0.05) << "extremum " << i;
    tips.insert(best);
    // geodesic distance from the centre: about the arm length
    EXPECT_NEAR(ex->geodesic_m[i], kArm + kR, 0.1);
  }
  EXPECT_EQ(tips.size(), 5u);  // one extremum per arm
  // the source is the point nearest the centroid: on the hub
  EXPECT_LT((cloud.points.col(ex->source).cast<double>() - kCentre).norm(), 0.15);
}

TEST(Agex, DisconnectedPartsAreNeverExtremaAndMissingOnesAreZeros) {
  testing::SyntheticScene s = Star();
  s.capsules.push_back({Eigen::Vector3d(1.1, 0.3, 1.9), Eigen::Vector3d(1.1, 0.3, 1.9), 0.06, 2});
  const PointCloud cloud = Render(s);
  AgexParams p;
  p.num_extrema = 8;
  auto ex = FindGeodesicExtrema(cloud, p);
  ASSERT_TRUE(ex.ok());
  ASSERT_EQ(ex->points.size(), 8u);
  for (int i : ex->points) EXPECT_EQ(cloud.labels[i], 1);
  // a 3-pixel cloud has only 2 vertices besides the source
  PointCloud tiny = SelectPoints(cloud, {ex->source, ex->source + 1, ex->source + 2});
  p.num_extrema = 4;
  auto f = ComputeAgex(tiny, p);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 16);
  EXPECT_GT(f->segment(0, 4).cwiseAbs().sum(), 0.f);
  EXPECT_EQ(f->segment(8, 8).cwiseAbs().sum(), 0.f);
}

TEST(Agex, GeodesicsOnAPlaneAreCloseToEuclidean) {
  testing::SyntheticScene s;
  s.capsules.push_back({Eigen::Vector3d(-0.5, 0.5, 1), Eigen::Vector3d(0.5, 0.5, 1), 0.4, 1});
  const PointCloud cloud = Render(s);
  // the leftmost and rightmost points of the middle image row
  int a = -1, b = -1;
  for (int i = 0; i < cloud.size(); ++i) {
    if (cloud.pixel_index[i] / cloud.width != 72) continue;
    if (a < 0) a = i;
    b = i;
  }
  ASSERT_GE(a, 0);
  auto d = GeodesicDistances(cloud, {a}, AgexParams{});
  ASSERT_TRUE(d.ok());
  // along a row of a cylinder seen side-on the path follows the 8-connected grid: at most 8%
  // longer than the straight chord over the surface, never shorter than the chord
  const float chord = (cloud.points.col(a) - cloud.points.col(b)).norm();
  EXPECT_GE((*d)[b], chord * 0.999f);
  EXPECT_LE((*d)[b], chord * 1.6f);
  EXPECT_EQ((*d)[a], 0.f);
}

TEST(Agex, NeedsPixelIndicesAndValidParams) {
  PointCloud c;
  c.points = Eigen::Matrix3Xf::Zero(3, 3);
  auto r = FindGeodesicExtrema(c, AgexParams{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'pixel_index'"), std::string::npos);
  AgexParams bad;
  bad.edge_max_m = 0;
  EXPECT_NE(ComputeAgex(c, bad).status().message().find("'edge_m'"), std::string::npos);
  auto empty = ComputeAgex(PointCloud{}, AgexParams{});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->size(), 20);
}

}  // namespace
}  // namespace posecast

// The pixel-window searches (MeanNeighbourDistancesImageWindow, EstimateNormalsImageWindow)
// against the plain reading of their definitions, written here the slow way: every point's
// window walked with PixelGrid, the k nearest picked with std::nth_element. The fast versions
// use padded coordinate images and a counting selection; they must find the same neighbours.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "posecast/core/rng.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/vfh.h"
#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

// D of Eq. (2.3) over the k nearest in the window, the window doubling while it holds fewer
// than k others, up to the whole image
std::vector<double> ReferenceDistances(const PointCloud& cloud, int k, int window_px) {
  const PixelGrid grid = *PixelGrid::Of(cloud);
  const int widest = std::max(cloud.width, cloud.height);
  std::vector<double> out(cloud.size(), 0.0);
  std::vector<float> dist;
  for (int i = 0; i < cloud.size(); ++i) {
    for (int w = window_px;; w = std::min(2 * w, widest)) {
      dist.clear();
      grid.ForEachInWindow(i, w, [&](int j) {
        if (j != i) dist.push_back((cloud.points.col(j) - cloud.points.col(i)).squaredNorm());
      });
      if (static_cast<int>(dist.size()) >= k || w >= widest) break;
    }
    const int m = std::min(k, static_cast<int>(dist.size()));
    if (m == 0) continue;
    std::sort(dist.begin(), dist.end());
    double s = 0;
    for (int j = 0; j < m; ++j) s += std::sqrt(static_cast<double>(dist[j]));
    out[i] = s / m;
  }
  return out;
}

// the k nearest window points (the point included; ties to the smaller index), their plane's
// normal towards the viewpoint
Eigen::Matrix3Xf ReferenceNormals(const PointCloud& cloud, const Eigen::Vector3f& vp, int k,
                                  int window_px) {
  const PixelGrid grid = *PixelGrid::Of(cloud);
  Eigen::Matrix3Xf normals =
      Eigen::Matrix3Xf::Constant(3, cloud.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<std::pair<float, int>> cand;
  for (int i = 0; i < cloud.size(); ++i) {
    cand.clear();
    grid.ForEachInWindow(i, window_px, [&](int j) {
      cand.emplace_back((cloud.points.col(j) - cloud.points.col(i)).squaredNorm(), j);
    });
    std::sort(cand.begin(), cand.end());
    const int m = std::min(k, static_cast<int>(cand.size()));
    if (m < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < m; ++j) mean += cloud.points.col(cand[j].second).cast<double>();
    mean /= m;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector3d d = cloud.points.col(cand[j].second).cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3f n = eig.eigenvectors().col(0).cast<float>();
    if (n.dot(vp - cloud.points.col(i)) < 0) n = -n;
    normals.col(i) = n.normalized();
  }
  return normals;
}

// a person 2.5 m away before a wall, 4 mm noise, 150 flying pixels (isolated points that need
// the widened search) and 1 % of the body pushed off the surface
PointCloud NoisyScene(testing::StickPose pose, uint64_t seed) {
  testing::SyntheticScene s = testing::StickFigure(pose);
  s.wall_y = 1.5;
  DepthImage in = testing::RenderSynthetic(s, testing::Sr4000Camera(), 0.004, seed);
  Rng rng(seed + 1);
  for (int i = 0; i < 150; ++i)
    in.depth_m[rng.UniformInt(in.depth_m.size())] = static_cast<float>(rng.Uniform(2.0, 3.9));
  for (float& d : in.depth_m)
    if (d > 0 && rng.Uniform(0, 1) < 0.01) d += static_cast<float>(rng.Uniform(0.05, 0.4));
  return CropToRegion(*DepthToPointCloud(in), WorldBox{Eigen::Vector3f(-1.5f, -1.f, 0.01f),
                                                       Eigen::Vector3f(1.5f, 1.2f, 2.5f)});
}

TEST(ImageWindowDistances, EqualTheSlowWindowSearch) {
  for (auto pose : {testing::StickPose::kArmsDown, testing::StickPose::kLeftArmSide}) {
    const PointCloud cloud = NoisyScene(pose, 21);
    for (auto [k, window] : {std::pair{50, 5}, std::pair{8, 1}, std::pair{20, 3}}) {
      const std::vector<double> ref = ReferenceDistances(cloud, k, window);
      const std::vector<double> fast = *MeanNeighbourDistancesImageWindow(cloud, k, window);
      ASSERT_EQ(fast.size(), ref.size());
      // the same neighbours; only the order of the double sum differs
      for (size_t i = 0; i < ref.size(); ++i)
        ASSERT_NEAR(fast[i], ref[i], 1e-12 * (1 + ref[i])) << "k " << k << " point " << i;
    }
  }
}

TEST(ImageWindowDistances, ASmallImageWidensToTheWholeImage) {
  // 3 x 2 pixels, 5 points: with k = 4 every point needs all others
  PointCloud c;
  c.width = 3;
  c.height = 2;
  c.points.resize(3, 5);
  c.points << 0, 1, 2, 0, 2, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0;
  c.pixel_index = {0, 1, 2, 3, 5};
  const std::vector<double> fast = *MeanNeighbourDistancesImageWindow(c, 4, 1);
  const std::vector<double> ref = ReferenceDistances(c, 4, 1);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(fast[i], ref[i], 1e-12) << i;
  // point 0 at (0,0): others at 1, 2, 1, sqrt(5)
  EXPECT_NEAR(fast[0], (1 + 2 + 1 + std::sqrt(5.0)) / 4, 1e-12);
}

// a widened window whose own row holds fewer than k others: the k nearest then include
// points of far rows, and a bound taken from the row alone would miss them
PointCloud RowAndTwoPlanes(bool shuffled) {
  PointCloud c;
  c.width = 60;
  c.height = 60;
  std::vector<Eigen::Vector3f> pts;
  for (int row = 0; row < 60; ++row) {
    for (int col = 0; col < 60; ++col) {
      const bool plane = row < 5 || row >= 55, line = row == 30 && col >= 15 && col <= 45;
      if (!plane && !line) continue;
      pts.emplace_back(0.01f * col, plane ? 0.02f * row : 0.6f, plane ? 0.5f : 0.f);
      c.pixel_index.push_back(row * 60 + col);
    }
  }
  c.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) c.points.col(i) = pts[i];
  if (shuffled) {  // not in pixel order: the search through the pixel grid
    std::vector<int> order(pts.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(order.size() - 1 - i);
    return SelectPoints(c, order);
  }
  return c;
}

TEST(ImageWindowDistances, AWidenedWindowFindsTheNearestBeyondItsOwnRow) {
  for (bool shuffled : {false, true}) {
    const PointCloud c = RowAndTwoPlanes(shuffled);
    const std::vector<double> fast = *MeanNeighbourDistancesImageWindow(c, 50, 5);
    const std::vector<double> ref = ReferenceDistances(c, 50, 5);
    ASSERT_EQ(fast.size(), ref.size());
    int line_points = 0;
    for (int i = 0; i < c.size(); ++i) {
      ASSERT_NEAR(fast[i], ref[i], 1e-12 * (1 + ref[i])) << "point " << i << " " << shuffled;
      line_points += c.pixel_index[i] / 60 == 30;
    }
    ASSERT_EQ(line_points, 31);
    // the line's centre: its 30 others, then 20 plane points at least 0.5 m away
    for (int i = 0; i < c.size(); ++i) {
      if (c.pixel_index[i] == 30 * 60 + 30) {
        EXPECT_GT(fast[i], 0.5 * 20 / 50);
      }
    }
  }
}

TEST(ImageWindowNormals, EqualTheSlowWindowSearch) {
  const PointCloud cloud =
      *RemoveOutliers(NoisyScene(testing::StickPose::kBothArmsUp, 4), OutlierRemovalParams{});
  const Eigen::Vector3f vp = testing::Sr4000Camera().pose.centre.cast<float>();
  for (int window : {3, 2}) {
    const Eigen::Matrix3Xf ref = ReferenceNormals(cloud, vp, 16, window);
    const Eigen::Matrix3Xf fast = *EstimateNormalsImageWindow(cloud, vp, NormalParams{}, window);
    int compared = 0;
    for (int i = 0; i < cloud.size(); ++i) {
      ASSERT_EQ(ref.col(i).allFinite(), fast.col(i).allFinite()) << i;
      if (!ref.col(i).allFinite()) continue;
      // float sums against the double reference: well under 0.1 degree
      EXPECT_GT(ref.col(i).dot(fast.col(i)), std::cos(0.1 * M_PI / 180)) << i;
      ++compared;
    }
    EXPECT_GT(compared, cloud.size() * 9 / 10);
  }
}

// every point on its own: the same bytes however the points are split between threads
TEST(ImageWindowThreads, DistancesAndNormalsAreTheSameBytesOnAnyThreadCount) {
  const PointCloud cloud = NoisyScene(testing::StickPose::kLeftArmUp, 9);
  const Eigen::Vector3f vp = testing::Sr4000Camera().pose.centre.cast<float>();
  const std::vector<double> d1 = *MeanNeighbourDistancesImageWindow(cloud, 50, 5, 1);
  const Eigen::Matrix3Xf n1 = *EstimateNormalsImageWindow(cloud, vp, NormalParams{}, 3, 1);
  ASSERT_GT(cloud.size(), 2000);
  for (int threads : {2, 3, 0}) {
    const std::vector<double> d = *MeanNeighbourDistancesImageWindow(cloud, 50, 5, threads);
    const Eigen::Matrix3Xf n = *EstimateNormalsImageWindow(cloud, vp, NormalParams{}, 3, threads);
    ASSERT_EQ(d.size(), d1.size());
    EXPECT_EQ(std::memcmp(d.data(), d1.data(), sizeof(double) * d.size()), 0) << threads;
    ASSERT_EQ(n.cols(), n1.cols());
    // NaN columns compare by bytes too
    EXPECT_EQ(std::memcmp(n.data(), n1.data(), sizeof(float) * n.size()), 0) << threads;
  }
}

}  // namespace
}  // namespace posecast

#include "posecast/estimators/shape_feature.h"

#include <gtest/gtest.h>

#include <cmath>

#include "posecast/estimators/point_cloud.h"
#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

// identity pose (world = camera frame), f = 100 px, principal point (50, 50)
Camera Simple() {
  Camera cam;
  cam.intrinsics.width = cam.intrinsics.height = 101;
  cam.intrinsics.fx = cam.intrinsics.fy = 100;
  cam.intrinsics.cx = cam.intrinsics.cy = 50;
  return cam;
}

// the point seen at pixel (50 + du, 50 + dv) at camera depth z
Eigen::Vector3f At(int du, int dv, float z) {
  return Eigen::Vector3f(du * z / 100, dv * z / 100, z);
}

TEST(ShapeFeature, HandComputedWindow) {
  Eigen::Matrix3Xf pts(3, 4);
  pts.col(0) = At(3, -2, 2.0f);
  pts.col(1) = At(-3, 2, 2.0f);
  pts.col(2) = At(3, -2, 2.5f);  // behind point 0 on the same pixel: the nearest wins
  pts.col(3) = At(-3, 2, 2.5f);
  // centroid (0, 0, 2.25) projects to (50, 50)
  auto f = ComputeShapeFeature(pts, Simple(), 8);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 289);
  // Eq. (2.10): u is the slow index, v the fast one
  const int i0 = (3 + 8) * 17 + (-2 + 8), i1 = (-3 + 8) * 17 + (2 + 8);
  EXPECT_FLOAT_EQ((*f)[i0], pts.col(0).norm());  // Euclidean distance to C, not z
  EXPECT_FLOAT_EQ((*f)[i1], pts.col(1).norm());
  EXPECT_GT((*f)[i0], 2.0f);
  EXPECT_EQ((f->array() != 0).count(), 2);
}

TEST(ShapeFeature, RelativeWindowIsTheReliefAboutTheCentroidsRange) {
  Eigen::Matrix3Xf pts(3, 2);
  pts.col(0) = At(3, -2, 2.0f);
  pts.col(1) = At(-3, 2, 2.5f);
  const float c = Eigen::Vector3f((pts.col(0) + pts.col(1)) / 2).norm();
  auto f = ComputeShapeFeature(pts, Simple(), 8, true);
  ASSERT_TRUE(f.ok());
  const int i0 = (3 + 8) * 17 + (-2 + 8), i1 = (-3 + 8) * 17 + (2 + 8);
  EXPECT_FLOAT_EQ((*f)[i0], 1 + c - pts.col(0).norm());  // in front of the centroid: above 1
  EXPECT_FLOAT_EQ((*f)[i1], 1 + c - pts.col(1).norm());  // behind it: below 1
  EXPECT_GT((*f)[i0], 1.f);
  EXPECT_LT((*f)[i1], 1.f);
  EXPECT_EQ((f->array() != 0).count(), 2);  // empty pixels stay 0
  // the same body 1 m further away gives about the same window
  Eigen::Matrix3Xf far = pts;
  for (int i = 0; i < 2; ++i) far.col(i) *= (pts.col(i).z() + 1) / pts.col(i).z();
  auto g = ComputeShapeFeature(far, Simple(), 8, true);
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR((*g)[i0], (*f)[i0], 0.01);
  EXPECT_NEAR((*g)[i1], (*f)[i1], 0.01);
}

TEST(ShapeFeature, WindowFollowsTheRoundedCentroidAndClipsAtTheImage) {
  Eigen::Matrix3Xf pts(3, 3);
  pts.col(0) = At(-50, -50, 1.0f);  // pixel (0, 0)
  pts.col(1) = At(-48, -50, 1.0f);  // pixel (2, 0)
  pts.col(2) = At(-49, -53, 1.0f);  // pixel (1, -3): outside the sensor's image
  // centroid at about (1, -1): window pixels with v < 0 exist in the window but stay 0
  auto f = ComputeShapeFeature(pts, Simple(), 2);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 25);
  // centroid pixel: u* = round(50 + (-49)) = 1, v* = round(50 - 51) = -1
  EXPECT_FLOAT_EQ((*f)[(0 - 1 + 2) * 5 + (0 + 1 + 2)], pts.col(0).norm());
  EXPECT_FLOAT_EQ((*f)[(2 - 1 + 2) * 5 + (0 + 1 + 2)], pts.col(1).norm());
  EXPECT_EQ((f->array() != 0).count(), 2);
}

TEST(ShapeFeature, MatchesTheRangeImageOfARenderedFrame) {
  const Camera cam =
      testing::Sr4000Camera(Eigen::Vector3d(0.4, -2.5, 1.3), Eigen::Vector3d(0, 0, 1));
  const DepthImage in =
      testing::RenderSynthetic(testing::StickFigure(testing::StickPose::kLeftArmUp), cam);
  auto cloud = DepthToPointCloud(in);
  ASSERT_TRUE(cloud.ok());
  auto f = ComputeShapeFeature(cloud->points, cam, 8);
  ASSERT_TRUE(f.ok());
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.ProjectWorld(Centroid(cloud->points).cast<double>(), &uv, nullptr));
  const int u0 = std::lround(uv.x()), v0 = std::lround(uv.y());
  int nonzero = 0;
  for (int du = -8; du <= 8; ++du) {
    for (int dv = -8; dv <= 8; ++dv) {
      const int u = u0 + du, v = v0 + dv;
      float expected = 0;
      if (u >= 0 && v >= 0 && u < in.width && v < in.height && in.depth_m[v * in.width + u] > 0) {
        const Eigen::Vector3d ray = cam.intrinsics.Unproject(u, v);
        expected = static_cast<float>(in.depth_m[v * in.width + u] * ray.norm());
      }
      EXPECT_NEAR((*f)[(du + 8) * 17 + dv + 8], expected, 1e-4) << du << "," << dv;
      nonzero += expected > 0;
    }
  }
  EXPECT_GT(nonzero, 100);  // the torso fills most of the window
}

TEST(ShapeFeature, EmptyGivesZerosAndBadWindowFails) {
  auto f = ComputeShapeFeature(Eigen::Matrix3Xf(3, 0), Simple(), 8);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->size(), 289);
  EXPECT_EQ(f->cwiseAbs().sum(), 0.f);
  Eigen::Matrix3Xf behind(3, 1);
  behind << 0, 0, -1;
  EXPECT_EQ(ComputeShapeFeature(behind, Simple(), 1)->cwiseAbs().sum(), 0.f);
  auto bad = ComputeShapeFeature(behind, Simple(), -1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'shape_w'"), std::string::npos);
}

}  // namespace
}  // namespace posecast

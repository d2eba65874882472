#include "posecast/estimators/point_cloud.h"

#include <gtest/gtest.h>

#include <cmath>

#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

TEST(DepthToPointCloud, PointsReprojectToTheirPixelAtTheirDepth) {
  const Camera cam =
      testing::Sr4000Camera(Eigen::Vector3d(0.3, -2.4, 1.2), Eigen::Vector3d(0, 0, 0.9));
  const DepthImage in =
      testing::RenderSynthetic(testing::StickFigure(testing::StickPose::kLeftArmUp), cam);
  auto cloud = DepthToPointCloud(in);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  int valid = 0;
  for (float d : in.depth_m) valid += d > 0;
  ASSERT_EQ(cloud->size(), valid);
  ASSERT_GT(valid, 1000);
  for (int i = 0; i < cloud->size(); ++i) {
    Eigen::Vector2d uv;
    double z = 0;
    ASSERT_TRUE(cam.ProjectWorld(cloud->points.col(i).cast<double>(), &uv, &z));
    const int p = cloud->pixel_index[i];
    EXPECT_NEAR(uv.x(), p % in.width, 1e-3);
    EXPECT_NEAR(uv.y(), p / in.width, 1e-3);
    EXPECT_NEAR(z, in.depth_m[p], 1e-5);
    EXPECT_EQ(cloud->labels[i], in.labels[p]);
  }
  // row-major order is kept
  for (int i = 1; i < cloud->size(); ++i)
    EXPECT_LT(cloud->pixel_index[i - 1], cloud->pixel_index[i]);
}

TEST(DepthToPointCloud, SkipsInvalidPixels) {
  DepthImage in;
  in.width = 3;
  in.height = 2;
  in.camera.intrinsics = CameraIntrinsics::FromFov(3, 2, 60, 40);
  in.depth_m = {0.f, 1.f, NAN, -2.f, 2.f, INFINITY};
  auto cloud = DepthToPointCloud(in);
  ASSERT_TRUE(cloud.ok());
  ASSERT_EQ(cloud->size(), 2);
  EXPECT_EQ(cloud->pixel_index[0], 1);
  EXPECT_EQ(cloud->pixel_index[1], 4);
  EXPECT_TRUE(cloud->labels.empty());
  // identity pose: world = camera frame
  EXPECT_NEAR(cloud->points(2, 1), 2.f, 1e-6);
}

TEST(DepthToPointCloud, BadSizesNameTheField) {
  DepthImage in;
  in.width = 4;
  in.height = 2;
  in.camera.intrinsics = CameraIntrinsics::FromFov(4, 2, 60, 40);
  in.depth_m.assign(7, 1.f);
  auto cloud = DepthToPointCloud(in);
  ASSERT_FALSE(cloud.ok());
  EXPECT_NE(cloud.status().message().find("'depth_m'"), std::string::npos);
  in.depth_m.assign(8, 1.f);
  in.labels.assign(3, 0);
  EXPECT_NE(DepthToPointCloud(in).status().message().find("'labels'"), std::string::npos);
  in.labels.clear();
  in.camera.intrinsics = CameraIntrinsics::FromFov(5, 2, 60, 40);
  EXPECT_FALSE(DepthToPointCloud(in).ok());
}

TEST(SelectPoints, KeepsArraysInStep) {
  PointCloud c;
  c.points.resize(3, 3);
  c.points << 0, 1, 2, 3, 4, 5, 6, 7, 8;
  c.pixel_index = {10, 11, 12};
  c.labels = {1, 2, 3};
  const PointCloud s = SelectPoints(c, {2, 0});
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.points(0, 0), 2);
  EXPECT_EQ(s.pixel_index[0], 12);
  EXPECT_EQ(s.labels[1], 1);
  EXPECT_TRUE(Centroid(c.points).isApprox(Eigen::Vector3f(1, 4, 7)));
}

}  // namespace
}  // namespace posecast

#include "posecast/core/camera.h"

#include <gtest/gtest.h>

namespace posecast {
namespace {

TEST(CameraTest, FovRoundTrip) {
  const CameraIntrinsics k = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  EXPECT_NEAR(k.fov_x_deg(), 43.6, 1e-9);
  EXPECT_NEAR(k.fov_y_deg(), 34.6, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 87.5);
  EXPECT_DOUBLE_EQ(k.cy, 71.5);
  EXPECT_TRUE(k.Validate().ok());
}

TEST(CameraTest, ProjectUnprojectIsIdentityWithSkew) {
  CameraIntrinsics k = CameraIntrinsics::FromFov(320, 240, 60, 45);
  k.skew = 0.7;
  const Eigen::Vector3d p(0.3, -0.2, 2.5);
  const Eigen::Vector2d uv = k.Project(p);
  const Eigen::Vector3d ray = k.Unproject(uv.x(), uv.y());
  EXPECT_TRUE((ray * p.z()).isApprox(p, 1e-12));
  // the same through K as a matrix
  const Eigen::Vector3d h = k.K() * p;
  EXPECT_NEAR(h.x() / h.z(), uv.x(), 1e-12);
  EXPECT_NEAR(h.y() / h.z(), uv.y(), 1e-12);
}

TEST(CameraTest, LookAtAxes) {
  // looking along +Y from the origin, Z up: image right is +X, image down is -Z
  const CameraPose pose = CameraPose::LookAt({0, 0, 1}, {0, 5, 1});
  EXPECT_TRUE(pose.WorldToCamera({1, 0, 1}).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(pose.WorldToCamera({0, 0, 0}).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(pose.WorldToCamera({0, 3, 1}).isApprox(Eigen::Vector3d(0, 0, 3)));
  EXPECT_NEAR(pose.R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d x(0.4, 2.0, 1.3);
  EXPECT_TRUE(pose.CameraToWorld(pose.WorldToCamera(x)).isApprox(x));
}

TEST(CameraTest, ProjectionMatrixMatchesEq29) {
  Camera cam{CameraIntrinsics::FromFov(176, 144, 43.6, 34.6),
             CameraPose::LookAt({2.5, 0, 1}, {0, 0, 1})};
  const Eigen::Vector3d x(0.1, 0.2, 1.4);
  Eigen::Vector2d uv;
  double z;
  ASSERT_TRUE(cam.ProjectWorld(x, &uv, &z));
  const Eigen::Vector3d h = cam.Projection() * x.homogeneous();
  EXPECT_NEAR(h.x() / h.z(), uv.x(), 1e-9);
  EXPECT_NEAR(h.y() / h.z(), uv.y(), 1e-9);
  EXPECT_NEAR(z, 2.4, 1e-12);
  EXPECT_FALSE(cam.ProjectWorld({5, 0, 1}, &uv, &z));
}

TEST(CameraTest, ValidateNamesTheField) {
  CameraIntrinsics k = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  k.fy = -1;
  const Status s = k.Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'fy'"), std::string::npos);
}

}  // namespace
}  // namespace posecast

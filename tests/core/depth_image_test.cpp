#include "posecast/core/depth_image.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

DepthImage Valid() {
  DepthImage d;
  d.width = 4;
  d.height = 3;
  d.depth_m.assign(12, 1.5f);
  d.camera.intrinsics = CameraIntrinsics::FromFov(4, 3, 60, 45);
  d.camera.pose = CameraPose::LookAt({0, -2, 1}, {0, 0, 1});
  return d;
}

std::string Why(const DepthImage& d) { return d.Validate().message(); }

TEST(DepthImage, ValidatesSizesCameraAndPoseNamingTheField) {
  DepthImage d = Valid();
  EXPECT_TRUE(d.Validate().ok()) << Why(d);
  EXPECT_EQ(d.pixel_count(), 12u);
  d.labels.assign(12, 3);
  EXPECT_TRUE(d.Validate().ok());
  d.labels.pop_back();
  EXPECT_EQ(Why(d), "depth image: 'labels' holds 11 values, expected 0 or width * height = 12");
  d = Valid();
  d.depth_m.push_back(0);
  EXPECT_EQ(Why(d), "depth image: 'depth_m' holds 13 values, expected width * height = 12");
  d = Valid();
  d.width = 0;
  EXPECT_EQ(Why(d), "depth image: 'width' and 'height' must be positive, got 0 x 3");
  d = Valid();
  d.camera.intrinsics = CameraIntrinsics::FromFov(5, 3, 60, 45);
  EXPECT_EQ(Why(d), "depth image: camera intrinsics are 5 x 3, the image is 4 x 3");
  d = Valid();
  d.camera.pose.centre.x() = NAN;
  EXPECT_EQ(Why(d), "depth image: camera pose must be finite");
  d = Valid();
  d.camera.intrinsics.fx = -1;
  EXPECT_EQ(Why(d).rfind("depth image: camera", 0), 0u) << Why(d);
}

}  // namespace
}  // namespace posecast

// The organised-image paths (NeighbourSearch::kImageWindow, EstimateNormalsImageWindow, VISH
// with frame_normals) against the k-d tree paths they stand in for, on synthetic SR4000 frames
// of a person with ToF-like depth noise and scattered flying pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "posecast/core/rng.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/vfh.h"
#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

// a person 2.5 m away with 4 mm depth noise, and 1 % of its pixels pushed 5-40 cm off the
// surface (mixed pixels between body and background)
DepthImage NoisyPerson(testing::StickPose pose, uint64_t seed) {
  DepthImage in =
      testing::RenderSynthetic(testing::StickFigure(pose), testing::Sr4000Camera(), 0.004, seed);
  Rng rng(seed + 100);
  for (float& d : in.depth_m)
    if (d > 0 && rng.Uniform(0, 1) < 0.01) d += static_cast<float>(rng.Uniform(0.05, 0.4));
  return in;
}

PointCloud PersonCloud(testing::StickPose pose, uint64_t seed) {
  PointCloud raw = *DepthToPointCloud(NoisyPerson(pose, seed));
  return CropToRegion(
      raw, WorldBox{Eigen::Vector3f(-1.5f, -1.f, 0.01f), Eigen::Vector3f(1.5f, 1.2f, 2.5f)});
}

std::set<int> Pixels(const PointCloud& c) { return {c.pixel_index.begin(), c.pixel_index.end()}; }

TEST(OrganisedOutliers, KeepAtLeast99PercentOfWhatPclKeeps) {
  for (auto pose : {testing::StickPose::kArmsDown, testing::StickPose::kBothArmsUp,
                    testing::StickPose::kLeftArmForward}) {
    const PointCloud cloud = PersonCloud(pose, 5);
    OutlierRemovalParams tree;
    OutlierRemovalParams window = tree;
    window.search = NeighbourSearch::kImageWindow;
    const std::set<int> a = Pixels(*RemoveOutliers(cloud, tree));
    const std::set<int> b = Pixels(*RemoveOutliers(cloud, window));
    std::vector<int> both;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
    // the same decision for >= 99 % of the points, and most flying pixels removed by both
    const double agree = 1.0 - static_cast<double>(a.size() + b.size() - 2 * both.size()) /
                                   static_cast<double>(cloud.size());
    EXPECT_GE(agree, 0.99) << "pose " << static_cast<int>(pose) << ": kd-tree keeps " << a.size()
                           << ", window " << b.size() << ", both " << both.size() << " of "
                           << cloud.size();
    EXPECT_LT(b.size(), static_cast<size_t>(cloud.size()));
  }
}

TEST(OrganisedOutliers, WindowDistancesEqualTheExactOnesWhereTheWindowHoldsTheNeighbours) {
  const PointCloud cloud = PersonCloud(testing::StickPose::kArmsDown, 7);
  const std::vector<double> exact = MeanNeighbourDistancesBruteForce(cloud, 50);
  const std::vector<double> window = *MeanNeighbourDistancesImageWindow(cloud, 50, 5);
  int equal = 0;
  for (int i = 0; i < cloud.size(); ++i) {
    EXPECT_GE(window[i], exact[i] - 1e-6) << i;  // a subset can only give longer distances
    equal += std::abs(window[i] - exact[i]) < 1e-6;
  }
  // on the torso the 50 nearest lie within 5 pixels; along the 9 cm limbs some reach further,
  // which lengthens D a little without changing the keep/drop decision (test above)
  EXPECT_GE(equal, 0.8 * cloud.size()) << equal << " of " << cloud.size();
}

TEST(OrganisedOutliers, NeedPixelIndicesAndAValidWindow) {
  PointCloud loose = PersonCloud(testing::StickPose::kArmsDown, 1);
  loose.pixel_index.clear();
  OutlierRemovalParams p;
  p.search = NeighbourSearch::kImageWindow;
  auto r = RemoveOutliers(loose, p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("pixel indices"), std::string::npos) << r.status().message();
  p.window_px = 0;
  EXPECT_FALSE(p.Validate().ok());
}

double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.f, 1.f)) * 180.0 / M_PI;
}

TEST(OrganisedNormals, AgreeWithPclsKNearestNormals) {
  const PointCloud cloud = *RemoveOutliers(PersonCloud(testing::StickPose::kBothArmsUp, 3), {});
  const Eigen::Vector3f vp = testing::Sr4000Camera().pose.centre.cast<float>();
  NormalParams k16;
  const Eigen::Matrix3Xf pcl = *EstimateNormals(cloud.points, vp, k16);
  const Eigen::Matrix3Xf window = *EstimateNormalsImageWindow(cloud, vp, k16, 3);
  std::vector<double> angles;
  for (int i = 0; i < cloud.size(); ++i) {
    if (!pcl.col(i).allFinite()) continue;
    ASSERT_TRUE(window.col(i).allFinite()) << i;
    EXPECT_NEAR(window.col(i).norm(), 1.0, 1e-4);
    EXPECT_GT(window.col(i).dot(vp - cloud.points.col(i)), 0) << "faces the sensor, " << i;
    angles.push_back(AngleDeg(pcl.col(i), window.col(i)));
  }
  std::sort(angles.begin(), angles.end());
  EXPECT_LT(angles[angles.size() / 2], 1.0);        // median
  EXPECT_LT(angles[angles.size() * 9 / 10], 10.0);  // 90th percentile
}

TEST(OrganisedNormals, APlaneHasItsOwnNormal) {
  testing::SyntheticScene wall;
  wall.wall_y = 1.0;  // the plane y = 1 facing the camera at y = -2.5
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = *DepthToPointCloud(testing::RenderSynthetic(wall, cam));
  const Eigen::Matrix3Xf n =
      *EstimateNormalsImageWindow(cloud, cam.pose.centre.cast<float>(), NormalParams{}, 3);
  for (int i = 0; i < cloud.size(); i += 97)
    EXPECT_LT(AngleDeg(n.col(i), Eigen::Vector3f(0, -1, 0)), 0.5) << i;
}

TEST(OrganisedVish, SpecKeysRoundTripAndTheDefaultSpecIsUnchanged) {
  auto fast = MakeFeatureExtractor("VISH:frame_normals=1;outlier_search=window");
  ASSERT_TRUE(fast.ok()) << fast.status().ToString();
  EXPECT_NE((*fast)->spec().find(";outlier_search=window;outlier_window=5"), std::string::npos);
  EXPECT_NE((*fast)->spec().find(";frame_normals=1;normals_window=3"), std::string::npos);
  auto again = MakeFeatureExtractor((*fast)->spec());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)->spec(), (*fast)->spec());
  EXPECT_EQ((*MakeFeatureExtractor("VISH"))->spec().find("frame_normals"), std::string::npos);
  EXPECT_FALSE(MakeFeatureExtractor("VISH:outlier_search=octree").ok());
  // the fast VISH is close to the reference VISH of the same frame, and far from another pose's
  const DepthImage a = NoisyPerson(testing::StickPose::kLeftArmUp, 11);
  const DepthImage b = NoisyPerson(testing::StickPose::kRightArmUp, 11);
  auto slow = MakeFeatureExtractor("VISH");
  const Eigen::VectorXf fa = *(*fast)->Extract(a), sa = *(*slow)->Extract(a);
  const Eigen::VectorXf sb = *(*slow)->Extract(b);
  EXPECT_EQ(fa.size(), sa.size());
  EXPECT_LT((fa - sa).norm(), 0.5 * (sb - sa).norm());
}

}  // namespace
}  // namespace posecast

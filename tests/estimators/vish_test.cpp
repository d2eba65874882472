#include "posecast/estimators/vish.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "posecast/estimators/feature.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/shape_feature.h"
#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

using testing::StickPose;

PointCloud Body(StickPose pose, const Camera& cam, double noise_m = 0) {
  auto cloud =
      DepthToPointCloud(testing::RenderSynthetic(testing::StickFigure(pose), cam, noise_m));
  EXPECT_TRUE(cloud.ok());
  return *cloud;
}

TEST(VishParams, DimensionFollowsEq211) {
  EXPECT_EQ(VishParams{}.Dimension(), 4179);  // 7 x (308 + 289)
  VishParams p;
  p.hierarchy.splits = {{3, 2}, {2, 2}};
  p.shape_w = 4;
  EXPECT_EQ(p.Dimension(), 31 * (308 + 81));
  p.hierarchy.splits.clear();
  EXPECT_EQ(p.Dimension(), 308 + 81);
}

TEST(ComputeVish, NodesAreVfhThenShapeInBreadthFirstOrder) {
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = Body(StickPose::kLeftArmUp, cam);
  const VishParams params;
  auto f = ComputeVish(cloud, cam, params);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_EQ(f->size(), 4179);
  auto tree = BuildHierarchy(cloud, cam.pose, params.hierarchy);
  ASSERT_TRUE(tree.ok());
  for (int n = 0; n < 7; ++n) {
    const auto& idx = tree->nodes[n].points;
    ASSERT_FALSE(idx.empty()) << n;
    Eigen::Matrix3Xf pts(3, idx.size());
    for (size_t j = 0; j < idx.size(); ++j) pts.col(j) = cloud.points.col(idx[j]);
    auto vfh = ComputeVfh(pts, cam.pose.centre.cast<float>(), params.vfh);
    auto shape = ComputeShapeFeature(pts, cam, 8);
    ASSERT_TRUE(vfh.ok() && shape.ok());
    EXPECT_TRUE(f->segment(n * 597, 308).isApprox(*vfh)) << "node " << n;
    EXPECT_TRUE(f->segment(n * 597 + 308, 289).isApprox(*shape)) << "node " << n;
    EXPECT_GT(f->segment(n * 597 + 308, 289).maxCoeff(), 2.f) << "node " << n;
  }
}

TEST(ComputeVish, EmptyNodesGiveZeros) {
  // head and feet only: the middle row of the 3 x 2 split is empty
  const Camera cam = testing::Sr4000Camera();
  const PointCloud all = Body(StickPose::kArmsDown, cam);
  std::vector<int> keep;
  for (int i = 0; i < all.size(); ++i) {
    if (all.points(2, i) > 1.5f || all.points(2, i) < 0.3f) keep.push_back(i);
  }
  const PointCloud cloud = SelectPoints(all, keep);
  auto f = ComputeVish(cloud, cam, VishParams{});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->segment(3 * 597, 2 * 597).cwiseAbs().sum(), 0.f);
  EXPECT_GT(f->segment(1 * 597, 597).cwiseAbs().sum(), 0.f);
  EXPECT_GT(f->segment(5 * 597, 597).cwiseAbs().sum(), 0.f);
  auto empty = ComputeVish(PointCloud{}, cam, VishParams{});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->size(), 4179);
  EXPECT_EQ(empty->cwiseAbs().sum(), 0.f);
}

// The synthetic version of Fig. 2.9 / 2.10: a figure raising its left arm and its mirror image
// (right arm) seen from the front. The global VFH can hardly tell them apart; VISH can.
TEST(ComputeVish, SeparatesMirroredPosesThatTheGlobalVfhConfuses) {
  const Camera cam = testing::Sr4000Camera();
  auto vish = MakeFeatureExtractor("VISH");
  auto vfh = MakeFeatureExtractor("VFH");
  ASSERT_TRUE(vish.ok() && vfh.ok());
  auto features = [&](StickPose pose, const FeatureExtractor& e) {
    auto f = e.Extract(testing::RenderSynthetic(testing::StickFigure(pose), cam, 0.004, 3));
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    return *f;
  };
  const StickPose others[] = {StickPose::kArmsDown, StickPose::kBothArmsUp, StickPose::kLeftArmSide,
                              StickPose::kLeftArmForward};
  for (const FeatureExtractor* e : {vfh->get(), vish->get()}) {
    const Eigen::VectorXf left = features(StickPose::kLeftArmUp, *e);
    const Eigen::VectorXf right = features(StickPose::kRightArmUp, *e);
    double typical = 0;
    for (StickPose o : others) typical += (left - features(o, *e)).norm() / 4;
    const double mirror = (left - right).norm();
    std::printf("%s: |left - mirror| = %.2f, mean |left - other pose| = %.2f, ratio %.2f\n",
                e->name().c_str(), mirror, typical, mirror / typical);
    if (e->name() == "VFH") {
      EXPECT_LT(mirror, 0.5 * typical);
    } else {
      EXPECT_GT(mirror, 0.8 * typical);
    }
  }
}

}  // namespace
}  // namespace posecast

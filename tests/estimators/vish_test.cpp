#include "posecast/estimators/vish.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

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

// The cloud without the points of one node of the whole cloud's tree.
PointCloud Without(const PointCloud& cloud, const std::vector<int>& removed) {
  std::vector<bool> gone(cloud.size(), false);
  for (int i : removed) gone[i] = true;
  std::vector<int> keep;
  for (int i = 0; i < cloud.size(); ++i)
    if (!gone[i]) keep.push_back(i);
  return SelectPoints(cloud, keep);
}

// Sec. 4.4.1 on the k-d tree path: each node's normals come from its own points, so only the
// emptied leaf and the root change, and the root is the VISH of the remaining points in the
// whole cloud's cuboids.
TEST(ComputeVish, OccludedLeafIsZeroAndOnlyItsAncestorsChange) {
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = Body(StickPose::kLeftArmUp, cam, 0.003);
  const VishParams plain;
  ASSERT_FALSE(plain.frame_normals);
  auto full = ComputeVish(cloud, cam, plain);
  auto tree = BuildHierarchy(cloud, cam.pose, plain.hierarchy);
  ASSERT_TRUE(full.ok() && tree.ok());
  int refit_differs = 0;
  for (int k = 0; k < 6; ++k) {
    VishParams p = plain;
    p.occlude_leaf = k;
    auto f = ComputeVish(cloud, cam, p, 2);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    ASSERT_EQ(f->size(), 4179);
    ASSERT_FALSE(tree->nodes[1 + k].points.empty());
    EXPECT_EQ(f->segment((1 + k) * 597, 597).cwiseAbs().maxCoeff(), 0.f) << k;
    for (int j = 1; j <= 6; ++j) {
      if (j == 1 + k) continue;
      EXPECT_EQ(f->segment(j * 597, 597), full->segment(j * 597, 597)) << k << " " << j;
    }
    const PointCloud rest = Without(cloud, tree->nodes[1 + k].points);
    auto vfh = ComputeVfh(rest.points, cam.pose.centre.cast<float>(), p.vfh);
    auto shape = ComputeShapeFeature(rest.points, cam, p.shape_w);
    ASSERT_TRUE(vfh.ok() && shape.ok());
    EXPECT_EQ(f->segment(0, 308), *vfh) << k;
    EXPECT_EQ(f->segment(308, 289), *shape) << k;
    EXPECT_GT((f->segment(0, 597) - full->segment(0, 597)).norm(), 0.f) << k;
    // the same points with the cuboids re-fitted to them differ wherever the leaf held an
    // extreme of the cloud: the occlusion keeps the whole cloud's cuboids
    auto refit = ComputeVish(rest, cam, plain);
    ASSERT_TRUE(refit.ok());
    refit_differs += (*refit - *f).cwiseAbs().maxCoeff() > 0.f;
  }
  EXPECT_GT(refit_differs, 0);
}

// Sec. 4.4.1 on the organised-image path: the removed points are missing pixels of the frame,
// so a leaf keeps its VFH exactly when none of its points has a removed one in its normal
// window, and always keeps its shape feature.
TEST(ComputeVish, OccludedLeafWithFrameNormalsChangesOnlyTheNeighboursWindows) {
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = Body(StickPose::kLeftArmUp, cam, 0.003);
  VishParams plain;
  plain.frame_normals = true;
  auto full = ComputeVish(cloud, cam, plain);
  auto tree = BuildHierarchy(cloud, cam.pose, plain.hierarchy);
  ASSERT_TRUE(full.ok() && tree.ok());
  const int w = cloud.width, r = plain.normals_window_px;
  int untouched = 0, near = 0, near_changed = 0;
  for (int k = 0; k < 6; ++k) {
    VishParams p = plain;
    p.occlude_leaf = k;
    auto f = ComputeVish(cloud, cam, p, 2);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    EXPECT_EQ(f->segment((1 + k) * 597, 597).cwiseAbs().maxCoeff(), 0.f) << k;
    std::vector<bool> removed_pixel(static_cast<size_t>(w) * cloud.height, false);
    for (int i : tree->nodes[1 + k].points) removed_pixel[cloud.pixel_index[i]] = true;
    for (int j = 1; j <= 6; ++j) {
      if (j == 1 + k) continue;
      bool touched = false;
      for (int i : tree->nodes[j].points) {
        const int row = cloud.pixel_index[i] / w, col = cloud.pixel_index[i] % w;
        for (int y = std::max(0, row - r); y <= std::min(cloud.height - 1, row + r); ++y)
          for (int x = std::max(0, col - r); x <= std::min(w - 1, col + r); ++x)
            touched = touched || removed_pixel[static_cast<size_t>(y) * w + x];
      }
      EXPECT_EQ(f->segment(j * 597 + 308, 289), full->segment(j * 597 + 308, 289)) << k << j;
      const bool same_vfh = f->segment(j * 597, 308) == full->segment(j * 597, 308);
      if (!touched) {
        EXPECT_TRUE(same_vfh) << "leaf " << k << " occluded, node " << j;
        ++untouched;
      } else {
        ++near;
        near_changed += !same_vfh;
      }
    }
  }
  std::printf(
      "of 30 (occluded, other) leaf pairs: %d apart (same VFH), %d within the normal "
      "window, %d of them with another VFH\n",
      untouched, near, near_changed);
  EXPECT_GT(untouched, 0);
  EXPECT_GT(near_changed, 0);
}

TEST(ComputeVish, OccludedLeafOfTwoLevelsEmptiesItsParentsShare) {
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = Body(StickPose::kArmsDown, cam);
  VishParams p;
  p.hierarchy.splits = {{3, 2}, {2, 2}};
  p.shape_w = 3;
  const int dim = p.NodeDimension();
  auto full = ComputeVish(cloud, cam, p);
  ASSERT_TRUE(full.ok());
  // leaf 9 = node 7 + 9 = 16, the second child of node 3 (middle-left)
  p.occlude_leaf = 9;
  auto f = ComputeVish(cloud, cam, p);
  ASSERT_TRUE(f.ok());
  const auto block = [&](const Eigen::VectorXf& v, int n) { return v.segment(n * dim, dim); };
  EXPECT_EQ(block(*f, 16).cwiseAbs().maxCoeff(), 0.f);
  EXPECT_GT(block(*full, 16).cwiseAbs().maxCoeff(), 0.f);
  for (int n = 0; n < 31; ++n) {
    const bool changed = block(*f, n) != block(*full, n);
    EXPECT_EQ(changed, n == 0 || n == 3 || n == 16) << n;
  }
}

TEST(VishParams, OccludeLeafMustBeALeaf) {
  VishParams p;
  for (int ok : {-1, 0, 5}) {
    p.occlude_leaf = ok;
    EXPECT_TRUE(p.Validate().ok()) << ok;
  }
  for (int bad : {-2, 6}) {
    p.occlude_leaf = bad;
    const Status s = p.Validate();
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("'occlude_leaf'"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("[0, 5]"), std::string::npos) << s.message();
  }
  p.hierarchy.splits = {{3, 2}, {2, 2}};
  p.occlude_leaf = 23;
  EXPECT_TRUE(p.Validate().ok());
  p.hierarchy.splits.pop_back();
  auto r = ComputeVish(PointCloud{}, testing::Sr4000Camera(), p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'occlude_leaf'"), std::string::npos);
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

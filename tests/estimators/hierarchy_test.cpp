#include "posecast/estimators/hierarchy.h"

#include <gtest/gtest.h>

namespace posecast {
namespace {

CameraPose FrontCamera() {  // at -Y looking +Y: image right = world +X
  return CameraPose::LookAt(Eigen::Vector3d(0, -2.5, 1), Eigen::Vector3d(0, 0, 1));
}
CameraPose BackCamera() {  // at +Y looking -Y: image right = world -X
  return CameraPose::LookAt(Eigen::Vector3d(0, 2.5, 1), Eigen::Vector3d(0, 0, 1));
}

// one point in the middle of each of the 3 x 2 cells of x in [-0.3, 0.3], z in [0, 2.1], plus
// the two corners that fix the bounding cuboid
PointCloud SixCells() {
  PointCloud c;
  c.points.resize(3, 8);
  c.points.col(0) << -0.15f, 0, 1.75f;  // top, x < 0
  c.points.col(1) << 0.15f, 0, 1.75f;
  c.points.col(2) << -0.15f, 0.1f, 1.05f;
  c.points.col(3) << 0.15f, -0.1f, 1.05f;
  c.points.col(4) << -0.15f, 0, 0.35f;
  c.points.col(5) << 0.15f, 0, 0.35f;
  c.points.col(6) << -0.3f, 0, 0;    // bottom-left corner (x < 0)
  c.points.col(7) << 0.3f, 0, 2.1f;  // top-right corner (x > 0)
  return c;
}

TEST(HierarchyParams, NodeCountFollowsEq26) {
  EXPECT_EQ(HierarchyParams{}.NodeCount(), 7);
  EXPECT_EQ((HierarchyParams{{{3, 2}, {2, 2}}}.NodeCount()), 1 + 6 + 24);
  EXPECT_EQ((HierarchyParams{{{2, 1}, {1, 3}, {2, 2}}}.NodeCount()), 1 + 2 + 6 + 24);
  EXPECT_EQ(HierarchyParams{{}}.NodeCount(), 1);
}

TEST(CuboidSplit, FromCountPrefersRowsOverColumns) {
  EXPECT_EQ(CuboidSplit::FromCount(6).ToString(), "3x2");
  EXPECT_EQ(CuboidSplit::FromCount(4).ToString(), "2x2");
  EXPECT_EQ(CuboidSplit::FromCount(8).ToString(), "4x2");
  EXPECT_EQ(CuboidSplit::FromCount(9).ToString(), "3x3");
  EXPECT_EQ(CuboidSplit::FromCount(7).ToString(), "7x1");
}

TEST(HierarchyParams, ParsesAndRejects) {
  auto p = HierarchyParams::Parse("3x2/2x2");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->ToString(), "3x2/2x2");
  EXPECT_EQ(HierarchyParams::Parse("6")->ToString(), "3x2");
  EXPECT_EQ(HierarchyParams::Parse("none")->height(), 0);
  for (const char* bad : {"3x", "x2", "3y2", "0x2", "3x2/", "-1", "3x2x1"}) {
    auto r = HierarchyParams::Parse(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("'splits'"), std::string::npos) << bad;
  }
}

TEST(BuildHierarchy, NodesAreBreadthFirstRowsFromTopColumnsFromImageLeft) {
  auto tree = BuildHierarchy(SixCells(), FrontCamera(), HierarchyParams{});
  ASSERT_TRUE(tree.ok());
  ASSERT_EQ(tree->nodes.size(), 7u);
  EXPECT_EQ(tree->nodes[0].points.size(), 8u);
  EXPECT_EQ(tree->nodes[1].points, (std::vector<int>{0}));     // top-left
  EXPECT_EQ(tree->nodes[2].points, (std::vector<int>{1, 7}));  // top-right
  EXPECT_EQ(tree->nodes[3].points, (std::vector<int>{2}));
  EXPECT_EQ(tree->nodes[4].points, (std::vector<int>{3}));
  EXPECT_EQ(tree->nodes[5].points, (std::vector<int>{4, 6}));  // bottom-left
  EXPECT_EQ(tree->nodes[6].points, (std::vector<int>{5}));
  for (int n = 1; n <= 6; ++n) {
    EXPECT_EQ(tree->nodes[n].level, 1);
    EXPECT_EQ(tree->nodes[n].parent, 0);
  }
  // seen from behind, image left is world +X
  auto back = BuildHierarchy(SixCells(), BackCamera(), HierarchyParams{});
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->nodes[1].points, (std::vector<int>{1, 7}));
  EXPECT_EQ(back->nodes[6].points, (std::vector<int>{4, 6}));
}

TEST(BuildHierarchy, EveryLevelPartitionsTheCloudAndChildrenFollowParents) {
  PointCloud c;
  c.points = Eigen::Matrix3Xf::Random(3, 500);
  auto tree = BuildHierarchy(c, FrontCamera(), HierarchyParams{{{3, 2}, {2, 2}}});
  ASSERT_TRUE(tree.ok());
  ASSERT_EQ(tree->nodes.size(), 31u);
  std::vector<int> seen(500, 0);
  for (int n = 7; n < 31; ++n) {
    EXPECT_EQ(tree->nodes[n].level, 2);
    EXPECT_EQ(tree->nodes[n].parent, 1 + (n - 7) / 4);
    for (int i : tree->nodes[n].points) ++seen[i];
    // a child's points are a subset of its parent's
    const auto& parent = tree->nodes[tree->nodes[n].parent].points;
    for (int i : tree->nodes[n].points) {
      EXPECT_TRUE(std::binary_search(parent.begin(), parent.end(), i));
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  // level-2 cells of the top-left parent: its top-left child has the largest z
  const auto &a = tree->nodes[7], &d = tree->nodes[10];
  EXPECT_GT(a.lo.y(), d.lo.y());
  EXPECT_LT(a.lo.x(), d.lo.x());
}

TEST(BuildHierarchy, EmptyCellsAndEmptyClouds) {
  PointCloud c;
  c.points.resize(3, 2);
  c.points.col(0) << 0, 0, 2;  // only the top and bottom rows hold points
  c.points.col(1) << 0.2f, 0, 0;
  auto tree = BuildHierarchy(c, FrontCamera(), HierarchyParams{});
  ASSERT_TRUE(tree.ok());
  EXPECT_TRUE(tree->nodes[3].points.empty());
  EXPECT_TRUE(tree->nodes[4].points.empty());
  auto empty = BuildHierarchy(PointCloud{}, FrontCamera(), HierarchyParams{});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->nodes.size(), 7u);
  for (const auto& n : empty->nodes) EXPECT_TRUE(n.points.empty());
}

TEST(HierarchyParams, LeafCountIsTheLastLevel) {
  EXPECT_EQ(HierarchyParams{}.LeafCount(), 6);
  EXPECT_EQ((HierarchyParams{{{3, 2}, {2, 2}}}.LeafCount()), 24);
  EXPECT_EQ(HierarchyParams{{}}.LeafCount(), 1);
}

TEST(OccludeNode, EmptiesTheNodeAndItsAncestorsKeepingTheCuboids) {
  PointCloud c = SixCells();
  c.width = 4;
  c.height = 2;
  c.pixel_index = {0, 1, 2, 3, 4, 5, 6, 7};
  c.labels = {10, 11, 12, 13, 14, 15, 16, 17};
  auto tree = BuildHierarchy(c, FrontCamera(), HierarchyParams{});
  ASSERT_TRUE(tree.ok());
  const Hierarchy before = *tree;
  // node 2 (top-right) holds point 1 and the corner 7 that fixes the cuboid's top and right
  ASSERT_EQ(tree->nodes[2].points, (std::vector<int>{1, 7}));
  const PointCloud rest = OccludeNode(c, 2, &*tree);
  ASSERT_EQ(rest.size(), 6);
  const std::vector<int> kept = {0, 2, 3, 4, 5, 6};
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(rest.points.col(j), c.points.col(kept[j])) << j;
    EXPECT_EQ(rest.pixel_index[j], kept[j]);
    EXPECT_EQ(rest.labels[j], 10 + kept[j]);
  }
  EXPECT_EQ(rest.width, 4);
  EXPECT_EQ(rest.height, 2);
  EXPECT_EQ(tree->nodes[0].points, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(tree->nodes[1].points, (std::vector<int>{0}));
  EXPECT_TRUE(tree->nodes[2].points.empty());
  EXPECT_EQ(tree->nodes[3].points, (std::vector<int>{1}));
  EXPECT_EQ(tree->nodes[5].points, (std::vector<int>{3, 5}));
  for (size_t n = 0; n < tree->nodes.size(); ++n) {
    EXPECT_EQ(tree->nodes[n].lo, before.nodes[n].lo) << n;
    EXPECT_EQ(tree->nodes[n].hi, before.nodes[n].hi) << n;
  }
  // a tree fitted to the remaining points would be smaller: the cuboids are the whole cloud's
  auto refit = BuildHierarchy(rest, FrontCamera(), HierarchyParams{});
  ASSERT_TRUE(refit.ok());
  EXPECT_LT(refit->nodes[0].hi.y(), before.nodes[0].hi.y());

  // an inner node takes its descendants' points with it
  auto deep = BuildHierarchy(c, FrontCamera(), HierarchyParams{{{3, 2}, {2, 2}}});
  ASSERT_TRUE(deep.ok());
  const std::vector<int> removed = deep->nodes[3].points;  // the middle-left cuboid
  ASSERT_FALSE(removed.empty());
  const PointCloud deep_rest = OccludeNode(c, 3, &*deep);
  EXPECT_EQ(deep_rest.size(), c.size() - static_cast<int>(removed.size()));
  for (int child = 7 + 2 * 4; child < 7 + 3 * 4; ++child)
    EXPECT_TRUE(deep->nodes[child].points.empty()) << child;
}

TEST(BodyAxes, LateralIsImageRightOnTheFloor) {
  // a camera looking down at 40 degrees, rotated about Z
  const CameraPose pose = CameraPose::LookAt(Eigen::Vector3d(2, -2, 2.5), Eigen::Vector3d(0, 0, 1));
  const Eigen::Matrix3f a = BodyAxes(pose);
  EXPECT_NEAR(a(0, 2), 0.f, 1e-6);
  EXPECT_NEAR(a.row(0).norm(), 1.f, 1e-6);
  EXPECT_GT(a.row(0).dot(pose.R.row(0).cast<float>()), 0.7f);
  EXPECT_TRUE(a.row(1).isApprox(Eigen::RowVector3f(0, 0, 1)));
  EXPECT_NEAR(a.determinant(), 1.f, 1e-5);
}

}  // namespace
}  // namespace posecast

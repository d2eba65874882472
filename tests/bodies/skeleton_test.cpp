#include "posecast/bodies/skeleton.h"

#include <cmath>

#include <gtest/gtest.h>

namespace posecast {
namespace {

// root at the origin, a child 1 m up its local x, a grandchild 0.5 m further; world is shifted
Skeleton ThreeJointChain() {
  Skeleton s;
  s.joint_names = {"hip", "knee", "ankle"};
  s.parents = {-1, 0, 1};
  s.rest_rotation.assign(3, Eigen::Quaterniond::Identity());
  s.rest_translation = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                        Eigen::Vector3d(0.5, 0, 0)};
  s.rest_scale.assign(3, Eigen::Vector3d::Ones());
  s.root_parent = Eigen::Translation3d(0, 0, 2) * Eigen::Affine3d::Identity();
  return s;
}

TEST(SkeletonTest, JointIndexFindsExactNames) {
  const Skeleton s = ThreeJointChain();
  EXPECT_EQ(s.JointIndex("hip"), 0);
  EXPECT_EQ(s.JointIndex("ankle"), 2);
  EXPECT_EQ(s.JointIndex("Ankle"), -1);
  EXPECT_EQ(s.JointIndex(""), -1);
}

TEST(SkeletonTest, RestPoseCopiesRestValues) {
  Skeleton s = ThreeJointChain();
  s.rest_rotation[1] = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const SkeletonPose p = s.RestPose();
  ASSERT_EQ(p.rotation.size(), 3u);
  EXPECT_TRUE(p.rotation[1].isApprox(s.rest_rotation[1]));
  EXPECT_TRUE(p.translation[2].isApprox(Eigen::Vector3d(0.5, 0, 0)));
}

TEST(SkeletonTest, RestJointPositionsIncludeRootParent) {
  const Skeleton s = ThreeJointChain();
  const auto p = s.JointPositions(s.RestPose());
  EXPECT_NEAR((p[0] - Eigen::Vector3d(0, 0, 2)).norm(), 0, 1e-12);
  EXPECT_NEAR((p[1] - Eigen::Vector3d(1, 0, 2)).norm(), 0, 1e-12);
  EXPECT_NEAR((p[2] - Eigen::Vector3d(1.5, 0, 2)).norm(), 0, 1e-12);
}

TEST(SkeletonTest, RotationsComposeDownTheChain) {
  const Skeleton s = ThreeJointChain();
  SkeletonPose pose = s.RestPose();
  // +90 deg about z at the hip swings the leg onto +y; another +90 at the knee onto -x
  pose.rotation[0] = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  pose.rotation[1] = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  const auto g = s.GlobalTransforms(pose);
  EXPECT_NEAR((g[1].translation() - Eigen::Vector3d(0, 1, 2)).norm(), 0, 1e-12);
  EXPECT_NEAR((g[2].translation() - Eigen::Vector3d(-0.5, 1, 2)).norm(), 0, 1e-12);
  // the ankle's frame is rotated 180 deg about z
  EXPECT_NEAR((g[2].linear() * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitX()).norm(), 0,
              1e-12);
}

TEST(SkeletonTest, RestScaleScalesChildrenButIsNotPosed) {
  Skeleton s = ThreeJointChain();
  s.rest_scale[1] = Eigen::Vector3d(2, 2, 2);
  SkeletonPose pose = s.RestPose();
  const auto p = s.JointPositions(pose);
  // the knee's scale doubles the ankle's offset
  EXPECT_NEAR((p[2] - Eigen::Vector3d(2, 0, 2)).norm(), 0, 1e-12);
}

TEST(SkeletonTest, RootParentRotationAppliesToAll) {
  Skeleton s = ThreeJointChain();
  s.root_parent = Eigen::Affine3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  const auto p = s.JointPositions(s.RestPose());
  EXPECT_NEAR((p[2] - Eigen::Vector3d(1.5, 0, 0)).norm(), 0, 1e-12);
  s.rest_translation[1] = Eigen::Vector3d(0, 1, 0);  // local +y becomes world +z
  EXPECT_NEAR((s.JointPositions(s.RestPose())[1] - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace posecast

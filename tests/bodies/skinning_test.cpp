#include "posecast/bodies/skinning.h"

#include <string>

#include <gtest/gtest.h>

#include "posecast/bodies/skinned_mesh.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

std::string Body(const std::string& name) {
  return std::string(POSECAST_TEST_DATA_DIR) + "/bodies/" + name;
}

// rest rotations perturbed by up to ~0.6 rad about random axes, the root moved a little
SkeletonPose RandomPose(const Skeleton& s, Rng* rng) {
  SkeletonPose pose = s.RestPose();
  for (int j = 0; j < s.joint_count(); ++j) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rng->Normal(), rng->Normal(), rng->Normal()).normalized();
    pose.rotation[j] = pose.rotation[j] * Eigen::AngleAxisd(rng->Uniform(-0.6, 0.6), axis);
  }
  pose.translation[0] += Eigen::Vector3d(rng->Uniform(-0.2, 0.2), rng->Uniform(-0.2, 0.2), 0);
  return pose;
}

double MaxDiff(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xd& b) {
  return (a.cast<double>() - b).cwiseAbs().maxCoeff();
}

TEST(LinearBlendSkinnerTest, ThreadedEqualsSingleEqualsReferenceOnTheFemaleBody) {
  const auto mesh = LoadSkinnedMesh(Body("quaternius-human-female.glb"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_GT(mesh->vertex_count(), LinearBlendSkinner::kParallelThreshold);
  const LinearBlendSkinner skinner(*mesh);
  Rng rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const SkeletonPose pose = RandomPose(mesh->skeleton, &rng);
    TriangleMesh one, two;
    skinner.Skin(pose, &one, 1);
    skinner.Skin(pose, &two, 2);
    const Eigen::Matrix3Xd ref = SkinReference(*mesh, pose);
    ASSERT_EQ(one.vertex_count(), mesh->vertex_count());
    EXPECT_LT(MaxDiff(one.vertices, ref), 1e-5);
    EXPECT_LT(MaxDiff(two.vertices, ref), 1e-5);
    EXPECT_LT((one.vertices - two.vertices).cwiseAbs().maxCoeff(), 1e-5);
    // the pose really moved the body away from its rest shape
    const Eigen::Matrix3Xd rest = SkinReference(*mesh, mesh->skeleton.RestPose());
    EXPECT_GT((ref - rest).cwiseAbs().maxCoeff(), 0.1);
    EXPECT_TRUE(one.triangles == mesh->triangles);
    EXPECT_TRUE(two.triangles == mesh->triangles);
  }
}

TEST(LinearBlendSkinnerTest, RestPoseGivesNormalisedBindVertices) {
  for (const char* file : {"cesium-man.glb", "quaternius-human-male.glb"}) {
    const auto mesh = LoadSkinnedMesh(Body(file));
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    const LinearBlendSkinner skinner(*mesh);
    TriangleMesh out;
    skinner.Skin(mesh->skeleton.RestPose(), &out);
    const Eigen::Matrix3Xd expected = mesh->bind_to_world * mesh->bind_vertices.cast<double>();
    EXPECT_LT(MaxDiff(out.vertices, expected), 1e-5) << file;
    EXPECT_NEAR(out.vertices.row(2).minCoeff(), 0.0f, 1e-5) << file;
  }
}

TEST(LinearBlendSkinnerTest, ReusedOutputGetsFreshVerticesAndRightTriangles) {
  const auto mesh = LoadSkinnedMesh(Body("cesium-man.glb"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const LinearBlendSkinner skinner(*mesh);
  Rng rng(3);
  TriangleMesh out;
  out.triangles.setConstant(3, 5, 1u);  // stale triangles from elsewhere are replaced
  const SkeletonPose a = RandomPose(mesh->skeleton, &rng), b = RandomPose(mesh->skeleton, &rng);
  skinner.Skin(a, &out);
  skinner.Skin(b, &out);
  EXPECT_TRUE(out.triangles == mesh->triangles);
  EXPECT_LT(MaxDiff(out.vertices, SkinReference(*mesh, b)), 1e-5);
}

TEST(LinearBlendSkinnerTest, SkinMatricesAreGlobalTimesInverseBind) {
  const auto mesh = LoadSkinnedMesh(Body("cesium-man.glb"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const LinearBlendSkinner skinner(*mesh);
  Rng rng(11);
  const SkeletonPose pose = RandomPose(mesh->skeleton, &rng);
  const auto m = skinner.SkinMatrices(pose);
  const auto g = mesh->skeleton.GlobalTransforms(pose);
  ASSERT_EQ(m.size(), g.size());
  for (size_t j = 0; j < m.size(); ++j)
    EXPECT_LT((m[j].cast<double>() - (g[j] * mesh->inverse_bind[j]).matrix().topRows<3>())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6);
}

TEST(LinearBlendSkinnerTest, VertexNormalsAreUnitAndPointOutwards) {
  const auto mesh = LoadSkinnedMesh(Body("quaternius-human-male.glb"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const LinearBlendSkinner skinner(*mesh);
  TriangleMesh out;
  skinner.Skin(mesh->skeleton.RestPose(), &out);
  const Eigen::Matrix3Xf n = skinner.VertexNormals(out);
  ASSERT_EQ(n.cols(), out.vertices.cols());
  // on the torso (the middle height band, near the body axis) normals face away from the axis
  int outward = 0, counted = 0;
  for (int i = 0; i < n.cols(); ++i) {
    EXPECT_NEAR(n.col(i).norm(), 1.0f, 1e-4);
    const Eigen::Vector3f v = out.vertices.col(i);
    if (v.z() < 1.0f || v.z() > 1.3f || std::abs(v.x()) > 0.15f) continue;
    const Eigen::Vector2f radial(v.x(), v.y());
    ++counted;
    outward += n.col(i).head<2>().dot(radial) > 0;
  }
  ASSERT_GT(counted, 50);
  EXPECT_GT(outward, 0.9 * counted);
}

}  // namespace
}  // namespace posecast

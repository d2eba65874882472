#include "posecast/bodies/skinned_mesh.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include "posecast/bodies/skinning.h"

namespace posecast {
namespace {

std::string Body(const std::string& name) {
  return std::string(POSECAST_TEST_DATA_DIR) + "/bodies/" + name;
}

struct BodyCase {
  const char* file;
  // counts after Assimp's Triangulate + JoinIdenticalVertices + LimitBoneWeights(4)
  int vertices;
  int triangles;
  int joints;
  double height_m;
  const char* top_joint;   // joint expected highest in the rest pose
  const char* foot_joint;  // a joint near the floor
};

// What the files hold and why the numbers differ from them:
// - quaternius-human-male.glb stores 7,399 vertices; JoinIdenticalVertices merges 8 that agree
//   within its tolerances, leaving 7,391. Its skin lists 66 joints, but Assimp 5.2 makes an
//   aiBone only for joints that carry weight: 59 (root, ball_leaf_l/r, ring_04_leaf_l/r and
//   thumb_04_leaf_l/r carry none, and root lies above the common ancestor pelvis).
// - quaternius-human-female.glb: 10,111 + 13,926 = 24,037 vertices in 2 primitives, none
//   merged; 61 of the skin's 66 joints carry weight.
// - cesium-man.glb stores 3,273 vertices; JoinIdenticalVertices merges them to 2,612.
const BodyCase kBodies[] = {
    {"quaternius-human-male.glb", 7391, 13757, 59, 1.830, "head_leaf", "foot_l"},
    {"quaternius-human-female.glb", 24037, 14244, 61, 1.806, "head_leaf", "foot_r"},
    {"cesium-man.glb", 2612, 4672, 19, 1.507, "Skeleton_neck_joint_2", "leg_joint_L_5"},
};

class ShippedBodyTest : public ::testing::TestWithParam<BodyCase> {};

TEST_P(ShippedBodyTest, LoadsWithExpectedCounts) {
  const BodyCase& c = GetParam();
  const auto mesh = LoadSkinnedMesh(Body(c.file));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->vertex_count(), c.vertices);
  EXPECT_EQ(mesh->triangle_count(), c.triangles);
  EXPECT_EQ(mesh->skeleton.joint_count(), c.joints);
  EXPECT_EQ(static_cast<int>(mesh->inverse_bind.size()), c.joints);
  EXPECT_EQ(mesh->source, Body(c.file));
  for (int j = 0; j < mesh->skeleton.joint_count(); ++j)
    EXPECT_LT(mesh->skeleton.parents[j], j) << mesh->skeleton.joint_names[j];
  EXPECT_EQ(mesh->skeleton.parents[0], -1);
  EXPECT_LT(mesh->triangles.maxCoeff(), static_cast<uint32_t>(c.vertices));
}

TEST_P(ShippedBodyTest, StandsOnTheFloorZUpWithHumanHeight) {
  const BodyCase& c = GetParam();
  const auto mesh = LoadSkinnedMesh(Body(c.file));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const Eigen::Matrix3Xd rest = SkinReference(*mesh, mesh->skeleton.RestPose());
  EXPECT_NEAR(rest.row(2).minCoeff(), 0.0, 1e-6);
  const double height = rest.row(2).maxCoeff();
  EXPECT_NEAR(height, c.height_m, 0.01);
  // the bodies stand in a T (or A) pose: arms spread along x, shallow along y
  EXPECT_LT(rest.row(1).maxCoeff() - rest.row(1).minCoeff(), 0.5);

  const Skeleton& sk = mesh->skeleton;
  const auto joints = sk.JointPositions(sk.RestPose());
  const int top = sk.JointIndex(c.top_joint), foot = sk.JointIndex(c.foot_joint);
  ASSERT_GE(top, 0);
  ASSERT_GE(foot, 0);
  for (int j = 0; j < sk.joint_count(); ++j)
    EXPECT_LE(joints[j].z(), joints[top].z() + 1e-9) << sk.joint_names[j];
  EXPECT_GT(joints[top].z() - joints[foot].z(), 0.6 * height);
  EXPECT_LT(joints[foot].z(), 0.2);
}

TEST_P(ShippedBodyTest, WeightsAreNormalisedAndIndicesValid) {
  const auto mesh = LoadSkinnedMesh(Body(GetParam().file));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const int n_joints = mesh->skeleton.joint_count();
  int bad_sum = 0, bad_index = 0, negative = 0;
  for (int i = 0; i < mesh->vertex_count(); ++i) {
    bad_sum += std::abs(mesh->joint_weights.col(i).cast<double>().sum() - 1.0) > 1e-6;
    negative += (mesh->joint_weights.col(i).array() < 0).any();
    for (int k = 0; k < 4; ++k) bad_index += mesh->joint_indices(k, i) >= n_joints;
  }
  EXPECT_EQ(bad_sum, 0);
  EXPECT_EQ(bad_index, 0);
  EXPECT_EQ(negative, 0);
  const std::vector<int> dominant = mesh->DominantJoint();
  ASSERT_EQ(static_cast<int>(dominant.size()), mesh->vertex_count());
  for (int i = 0; i < mesh->vertex_count(); i += 97) {
    int k;
    mesh->joint_weights.col(i).maxCoeff(&k);
    EXPECT_EQ(dominant[i], mesh->joint_indices(k, i));
  }
}

TEST_P(ShippedBodyTest, RestPoseSkinningReproducesNormalisedBindVertices) {
  const auto mesh = LoadSkinnedMesh(Body(GetParam().file));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const auto global = mesh->skeleton.GlobalTransforms(mesh->skeleton.RestPose());
  for (int j = 0; j < mesh->skeleton.joint_count(); ++j)
    EXPECT_LT(((global[j] * mesh->inverse_bind[j]).matrix() - mesh->bind_to_world.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-5)
        << mesh->skeleton.joint_names[j];
  const Eigen::Matrix3Xd expected = mesh->bind_to_world * mesh->bind_vertices.cast<double>();
  const Eigen::Matrix3Xd rest = SkinReference(*mesh, mesh->skeleton.RestPose());
  EXPECT_LT((rest - expected).cwiseAbs().maxCoeff(), 1e-5);
  // bind_to_world is a rotation to Z up, a unit scale and a floor shift, not the identity
  EXPECT_GT((mesh->bind_to_world.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(),
            0.5);
}

INSTANTIATE_TEST_SUITE_P(Bodies, ShippedBodyTest, ::testing::ValuesIn(kBodies),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(LoadSkinnedMeshTest, PlaceOnFloorOffKeepsFileHeight) {
  MeshLoadOptions options;
  options.place_on_floor = false;
  const auto mesh = LoadSkinnedMesh(Body("cesium-man.glb"), options);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const Eigen::Matrix3Xd rest = SkinReference(*mesh, mesh->skeleton.RestPose());
  // CesiumMan's feet sit at the file's origin, so the floor shift is small but not zero-forced
  EXPECT_NEAR(rest.row(2).maxCoeff() - rest.row(2).minCoeff(), 1.507, 0.01);
}

TEST(LoadSkinnedMeshTest, ExplicitUnitScalesTheBody) {
  MeshLoadOptions options;
  options.metres_per_unit = 0.5;
  const auto mesh = LoadSkinnedMesh(Body("quaternius-human-male.glb"), options);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const Eigen::Matrix3Xd rest = SkinReference(*mesh, mesh->skeleton.RestPose());
  EXPECT_NEAR(rest.row(2).maxCoeff(), 0.5 * 1.830, 0.005);
  EXPECT_NEAR(rest.row(2).minCoeff(), 0.0, 1e-6);
}

TEST(LoadSkinnedMeshTest, CesiumManCarriesItsWalk) {
  const auto mesh = LoadSkinnedMesh(Body("cesium-man.glb"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->animations.size(), 1u);
  const AnimationClip& clip = mesh->animations[0];
  EXPECT_NEAR(clip.duration_s, 2.0, 1e-3);
  ASSERT_EQ(static_cast<int>(clip.channels.size()), mesh->skeleton.joint_count());
  int animated = 0;
  for (const auto& c : clip.channels) animated += !c.rotations.empty();
  EXPECT_EQ(animated, 19);
  EXPECT_EQ(clip.channels[0].rotation_times_s.size(), 48u);
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(LoadSkinnedMeshTest, MissingFileIsNotFoundAndNamesIt) {
  const auto mesh = LoadSkinnedMesh("no/such/body.glb");
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), StatusCode::kNotFound);
  EXPECT_NE(mesh.status().message().find("no/such/body.glb"), std::string::npos);
}

TEST(LoadSkinnedMeshTest, GarbageReportsTheErrorAndTheFile) {
  // a .glb that is not one is refused by the glb check before Assimp sees it
  const std::string path = WriteTemp("garbage.glb", "glTF this is not a binary glTF");
  const auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(mesh.status().message().find(path), std::string::npos);
  EXPECT_NE(mesh.status().message().find("glb"), std::string::npos) << mesh.status().message();
  // a format only Assimp reads reports Assimp's error
  const std::string obj = WriteTemp("garbage.fbx", "this is not an FBX file at all");
  const auto fbx = LoadSkinnedMesh(obj);
  ASSERT_FALSE(fbx.ok());
  EXPECT_NE(fbx.status().message().find(obj), std::string::npos);
  EXPECT_NE(fbx.status().message().find("Assimp"), std::string::npos) << fbx.status().message();
}

TEST(LoadSkinnedMeshTest, UnskinnedMeshIsRejected) {
  const std::string path = WriteTemp("triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.status().message().find(path), std::string::npos);
  EXPECT_NE(mesh.status().message().find("skinned mesh"), std::string::npos)
      << mesh.status().message();
}

// Re-exports a shipped glTF body through Assimp's own exporters, optionally editing the scene
// first, so the COLLADA and FBX paths are exercised on known bodies.
std::string Reexport(const std::string& body, const char* format, const std::string& name,
                     void (*edit)(aiScene*) = nullptr) {
  Assimp::Importer importer;
  if (importer.ReadFile(Body(body), 0) == nullptr) return "";
  std::unique_ptr<aiScene> scene(importer.GetOrphanedScene());
  if (edit) edit(scene.get());
  const std::string path = ::testing::TempDir() + "/" + name;
  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), format, path) != AI_SUCCESS) return "";
  return path;
}

// re-exported files may order vertices differently: compare every 7th point to its nearest
double SampledSetDistance(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  double worst = 0;
  for (int i = 0; i < a.cols(); i += 7)
    worst = std::max(worst, (b.colwise() - a.col(i)).colwise().squaredNorm().minCoeff());
  for (int i = 0; i < b.cols(); i += 7)
    worst = std::max(worst, (a.colwise() - b.col(i)).colwise().squaredNorm().minCoeff());
  return std::sqrt(worst);
}

double Height(const SkinnedMesh& mesh) {
  const Eigen::Matrix3Xd rest = SkinReference(mesh, mesh.skeleton.RestPose());
  return rest.row(2).maxCoeff() - rest.row(2).minCoeff();
}

TEST(LoadSkinnedMeshTest, ColladaAndFbxCopiesMatchTheGlb) {
  const auto glb = LoadSkinnedMesh(Body("quaternius-human-male.glb"));
  ASSERT_TRUE(glb.ok()) << glb.status().ToString();
  // Assimp 5.2 cannot read back its own binary FBX, so the FBX copy is ASCII; it is written
  // in metres under a centimetre UnitScaleFactor, which the human-height fallback resolves
  for (const auto& [format, name] :
       {std::pair<const char*, const char*>{"collada", "male.dae"}, {"fbxa", "male.fbx"}}) {
    const std::string path = Reexport("quaternius-human-male.glb", format, name);
    ASSERT_FALSE(path.empty()) << format;
    const auto mesh = LoadSkinnedMesh(path);
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    EXPECT_EQ(mesh->vertex_count(), glb->vertex_count()) << name;
    EXPECT_EQ(mesh->skeleton.joint_count(), glb->skeleton.joint_count()) << name;
    EXPECT_NEAR(Height(*mesh), Height(*glb), 1e-3) << name;
    const Eigen::Matrix3Xd a = SkinReference(*mesh, mesh->skeleton.RestPose());
    const Eigen::Matrix3Xd b = SkinReference(*glb, glb->skeleton.RestPose());
    EXPECT_LT(SampledSetDistance(a, b), 1e-4) << name;
  }
}

// the second primitive's bind space moved by A: vertices by A^-1, offsets by * A
const aiMatrix4x4 kA = aiMatrix4x4(aiVector3D(1, 1, 1), aiQuaternion(aiVector3D(0, 1, 0), 0.7f),
                                   aiVector3D(0.3f, -0.2f, 0.1f));
void MoveSecondBindSpace(aiScene* scene) {
  aiMesh* mesh = scene->mMeshes[1];
  const aiMatrix4x4 a_inv = aiMatrix4x4(kA).Inverse();
  for (unsigned v = 0; v < mesh->mNumVertices; ++v) mesh->mVertices[v] = a_inv * mesh->mVertices[v];
  for (unsigned b = 0; b < mesh->mNumBones; ++b)
    mesh->mBones[b]->mOffsetMatrix = mesh->mBones[b]->mOffsetMatrix * kA;
}
void BreakOneOffset(aiScene* scene) {
  MoveSecondBindSpace(scene);
  scene->mMeshes[1]->mBones[3]->mOffsetMatrix = scene->mMeshes[1]->mBones[3]->mOffsetMatrix * kA;
}

TEST(LoadSkinnedMeshTest, PrimitivesWithShiftedBindSpacesAreMerged) {
  const auto glb = LoadSkinnedMesh(Body("quaternius-human-female.glb"));
  ASSERT_TRUE(glb.ok()) << glb.status().ToString();
  const std::string path = Reexport("quaternius-human-female.glb", "collada", "female_shifted.dae",
                                    &MoveSecondBindSpace);
  ASSERT_FALSE(path.empty());
  const auto mesh = LoadSkinnedMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->vertex_count(), glb->vertex_count());
  const Eigen::Matrix3Xd a = SkinReference(*mesh, mesh->skeleton.RestPose());
  const Eigen::Matrix3Xd b = SkinReference(*glb, glb->skeleton.RestPose());
  EXPECT_LT(SampledSetDistance(a, b), 1e-4);

  const std::string broken =
      Reexport("quaternius-human-female.glb", "collada", "female_broken.dae", &BreakOneOffset);
  ASSERT_FALSE(broken.empty());
  const auto bad = LoadSkinnedMesh(broken);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(bad.status().message().find(broken), std::string::npos);
}

// an animation of one joint with two keys, built by hand
TEST(AnimationClipTest, SampleLerpsSlerpsAndClamps) {
  Skeleton s;
  s.joint_names = {"a", "b"};
  s.parents = {-1, 0};
  s.rest_rotation.assign(2, Eigen::Quaterniond::Identity());
  s.rest_translation = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(7, 8, 9)};
  s.rest_scale.assign(2, Eigen::Vector3d::Ones());
  AnimationClip clip;
  clip.duration_s = 2.0;
  clip.channels.resize(2);
  auto& c = clip.channels[0];
  c.position_times_s = {0.5, 1.5};
  c.positions = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 4, 6)};
  c.rotation_times_s = {0.5, 1.5};
  // the second key is stored as -q: the short way is still +90 deg about z
  Eigen::Quaterniond q90(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  q90.coeffs() = -q90.coeffs();
  c.rotations = {Eigen::Quaterniond::Identity(), q90};

  const SkeletonPose mid = clip.Sample(s, 1.0);
  EXPECT_NEAR((mid.translation[0] - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mid.rotation[0]).angle(), M_PI / 4, 1e-9);
  EXPECT_NEAR((mid.rotation[0] * Eigen::Vector3d::UnitX() -
               Eigen::Vector3d(std::sqrt(0.5), std::sqrt(0.5), 0))
                  .norm(),
              0, 1e-9);
  // before the first key, after the last and beyond the duration: held values
  EXPECT_NEAR(clip.Sample(s, 0.1).translation[0].norm(), 0, 1e-12);
  EXPECT_NEAR((clip.Sample(s, 1.9).translation[0] - Eigen::Vector3d(2, 4, 6)).norm(), 0, 1e-12);
  EXPECT_NEAR((clip.Sample(s, 50).translation[0] - Eigen::Vector3d(2, 4, 6)).norm(), 0, 1e-12);
  EXPECT_NEAR(clip.Sample(s, -3).translation[0].norm(), 0, 1e-12);
  // a joint without keys keeps its rest values
  EXPECT_NEAR((mid.translation[1] - Eigen::Vector3d(7, 8, 9)).norm(), 0, 1e-12);
  EXPECT_TRUE(mid.rotation[1].isApprox(Eigen::Quaterniond::Identity()));
  // a quarter of the way
  EXPECT_NEAR(Eigen::AngleAxisd(clip.Sample(s, 0.75).rotation[0]).angle(), M_PI / 8, 1e-9);
}

}  // namespace
}  // namespace posecast

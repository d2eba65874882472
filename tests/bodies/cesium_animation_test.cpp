// CesiumMan's walk skinned through posecast (AnimationClip::Sample -> LinearBlendSkinner)
// against an independent evaluation of Assimp's own data: aiNodeAnim keys, aiNode transforms
// multiplied as aiMatrix4x4 down the tree, aiBone offset matrices and weights.
#include <map>
#include <string>
#include <vector>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

#include "posecast/bodies/skinned_mesh.h"
#include "posecast/bodies/skinning.h"

namespace posecast {
namespace {

const std::string kCesium = std::string(POSECAST_TEST_DATA_DIR) + "/bodies/cesium-man.glb";

// the reference: Assimp's scene evaluated directly at a tick time
class AssimpReference {
 public:
  AssimpReference() {
    importer_.SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, 4);
    scene_ = importer_.ReadFile(kCesium, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                             aiProcess_LimitBoneWeights);
  }
  const aiScene* scene() const { return scene_; }
  const aiAnimation* animation() const { return scene_->mAnimations[0]; }

  // world vertices (posecast frame: +90 deg about x, floor at the rest pose's lowest vertex)
  std::vector<aiVector3D> Vertices(double ticks, bool animate) const {
    std::map<std::string, const aiNodeAnim*> channels;
    if (animate)
      for (unsigned c = 0; c < animation()->mNumChannels; ++c)
        channels[animation()->mChannels[c]->mNodeName.C_Str()] = animation()->mChannels[c];
    std::map<std::string, aiMatrix4x4> global;
    Globals(scene_->mRootNode, aiMatrix4x4(), channels, ticks, &global);
    const aiMesh* mesh = scene_->mMeshes[0];
    std::vector<aiVector3D> out(mesh->mNumVertices, aiVector3D(0, 0, 0));
    std::vector<float> sum(mesh->mNumVertices, 0.f);
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiBone* bone = mesh->mBones[b];
      const aiMatrix4x4 m = global.at(bone->mName.C_Str()) * bone->mOffsetMatrix;
      for (unsigned k = 0; k < bone->mNumWeights; ++k) {
        const aiVertexWeight& w = bone->mWeights[k];
        out[w.mVertexId] += w.mWeight * (m * mesh->mVertices[w.mVertexId]);
        sum[w.mVertexId] += w.mWeight;
      }
    }
    for (size_t i = 0; i < out.size(); ++i) {
      const aiVector3D p = out[i] / sum[i];
      out[i] = aiVector3D(p.x, -p.z, p.y);  // y up -> z up
    }
    return out;
  }

 private:
  static aiVector3D Lerp(const aiVectorKey* keys, unsigned n, double t) {
    if (t <= keys[0].mTime) return keys[0].mValue;
    for (unsigned k = 1; k < n; ++k) {
      if (t > keys[k].mTime) continue;
      const float u =
          static_cast<float>((t - keys[k - 1].mTime) / (keys[k].mTime - keys[k - 1].mTime));
      return keys[k - 1].mValue + u * (keys[k].mValue - keys[k - 1].mValue);
    }
    return keys[n - 1].mValue;
  }
  static aiQuaternion Slerp(const aiQuatKey* keys, unsigned n, double t) {
    if (t <= keys[0].mTime) return keys[0].mValue;
    for (unsigned k = 1; k < n; ++k) {
      if (t > keys[k].mTime) continue;
      const float u =
          static_cast<float>((t - keys[k - 1].mTime) / (keys[k].mTime - keys[k - 1].mTime));
      aiQuaternion q;
      aiQuaternion::Interpolate(q, keys[k - 1].mValue, keys[k].mValue, u);
      return q.Normalize();
    }
    return keys[n - 1].mValue;
  }

  static void Globals(const aiNode* node, const aiMatrix4x4& parent,
                      const std::map<std::string, const aiNodeAnim*>& channels, double t,
                      std::map<std::string, aiMatrix4x4>* global) {
    aiMatrix4x4 local = node->mTransformation;
    const auto it = channels.find(node->mName.C_Str());
    if (it != channels.end()) {
      const aiNodeAnim* ch = it->second;
      aiVector3D s, p;
      aiQuaternion r;
      node->mTransformation.Decompose(s, r, p);  // rest values for channels without keys
      if (ch->mNumPositionKeys) p = Lerp(ch->mPositionKeys, ch->mNumPositionKeys, t);
      if (ch->mNumRotationKeys) r = Slerp(ch->mRotationKeys, ch->mNumRotationKeys, t);
      local = aiMatrix4x4(s, r, p);  // posecast does not pose scale: keep the node's own
    }
    const aiMatrix4x4 g = parent * local;
    (*global)[node->mName.C_Str()] = g;
    for (unsigned c = 0; c < node->mNumChildren; ++c)
      Globals(node->mChildren[c], g, channels, t, global);
  }

  Assimp::Importer importer_;
  const aiScene* scene_ = nullptr;
};

TEST(CesiumAnimationTest, PosecastSkinningMatchesAssimpsDataAtAndBetweenKeys) {
  const AssimpReference ref;
  ASSERT_NE(ref.scene(), nullptr);
  ASSERT_EQ(ref.scene()->mNumAnimations, 1u);
  const auto mesh = LoadSkinnedMesh(kCesium);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->animations.size(), 1u);
  const LinearBlendSkinner skinner(*mesh);

  // the reference's own floor: the lowest rest-pose vertex
  const std::vector<aiVector3D> rest = ref.Vertices(0, false);
  float floor_z = rest[0].z;
  for (const aiVector3D& v : rest) floor_z = std::min(floor_z, v.z);

  const aiAnimation* anim = ref.animation();
  const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
  const aiNodeAnim* ch0 = anim->mChannels[0];
  ASSERT_GT(ch0->mNumRotationKeys, 40u);
  std::vector<double> ticks;
  for (unsigned k : {0u, 1u, 17u, ch0->mNumRotationKeys - 1})
    ticks.push_back(ch0->mRotationKeys[k].mTime);
  for (unsigned k : {3u, 24u, 40u})  // between keys, at 0.5 and 0.3 of the gap
    for (double u : {0.5, 0.3})
      ticks.push_back((1 - u) * ch0->mRotationKeys[k].mTime + u * ch0->mRotationKeys[k + 1].mTime);

  double max_motion = 0;
  TriangleMesh first;
  for (double tick : ticks) {
    const std::vector<aiVector3D> expected = ref.Vertices(tick, true);
    TriangleMesh posed;
    skinner.Skin(mesh->animations[0].Sample(mesh->skeleton, tick / tps), &posed);
    ASSERT_EQ(posed.vertex_count(), static_cast<int>(expected.size()));
    double worst = 0;
    for (size_t i = 0; i < expected.size(); ++i) {
      const Eigen::Vector3d e(expected[i].x, expected[i].y, expected[i].z - floor_z);
      worst = std::max(worst, (posed.vertices.col(i).cast<double>() - e).norm());
    }
    EXPECT_LT(worst, 1e-4) << "at " << tick / tps << " s";
    if (first.vertex_count() == 0) first = posed;
    max_motion = std::max(
        max_motion, static_cast<double>((posed.vertices - first.vertices).cwiseAbs().maxCoeff()));
  }
  // the walk moves limbs by tens of centimetres: a frozen pose would fail above
  EXPECT_GT(max_motion, 0.1);
}

}  // namespace
}  // namespace posecast

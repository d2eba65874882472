#include "posecast/bodies/skinned_mesh.h"

#include "assimp_frames.h"
#include "gltf_check.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <utility>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "posecast/bodies/skinning.h"
#include "posecast/core/math.h"

namespace posecast {
namespace {

using assimp_frames::FileToZUp;
using assimp_frames::MetadataNumber;

constexpr int kMaxJoints = 65535;  // joint indices are stored as uint16

Eigen::Affine3d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m[r][c];
  return Eigen::Affine3d(e);
}

Eigen::Quaterniond ToEigen(const aiQuaternion& q) { return {q.w, q.x, q.y, q.z}; }

// T * R * S of a node transform; a mirroring (negative determinant) goes into the x scale.
void Decompose(const Eigen::Affine3d& m, Eigen::Vector3d* t, Eigen::Quaterniond* r,
               Eigen::Vector3d* s) {
  *t = m.translation();
  Eigen::Matrix3d l = m.linear();
  Eigen::Vector3d scale(l.col(0).norm(), l.col(1).norm(), l.col(2).norm());
  if (l.determinant() < 0) scale.x() = -scale.x();
  for (int i = 0; i < 3; ++i)
    if (scale[i] != 0) l.col(i) /= scale[i];
  *r = Eigen::Quaterniond(l).normalized();
  *s = scale;
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// scene-global transform of a node (product of the transforms from the scene root down)
Eigen::Affine3d SceneGlobal(const aiNode* node) {
  Eigen::Affine3d g = Eigen::Affine3d::Identity();
  for (const aiNode* n = node; n != nullptr; n = n->mParent) g = ToEigen(n->mTransformation) * g;
  return g;
}

bool ApproxEqual(const Eigen::Affine3d& a, const Eigen::Affine3d& b) {
  const double scale =
      std::max(1.0, std::max(a.matrix().cwiseAbs().maxCoeff(), b.matrix().cwiseAbs().maxCoeff()));
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() <= 1e-4 * scale;
}

struct Joints {
  std::vector<const aiNode*> nodes;  // parents first
  std::map<const aiNode*, int> index;
};

// the bone nodes and every node between them and their lowest common ancestor, parents first
Joints CollectJoints(const std::vector<const aiNode*>& bones) {
  std::vector<std::vector<const aiNode*>> paths;  // root-to-bone chains
  for (const aiNode* b : bones) {
    std::vector<const aiNode*> chain;
    for (const aiNode* n = b; n != nullptr; n = n->mParent) chain.push_back(n);
    std::reverse(chain.begin(), chain.end());
    paths.push_back(std::move(chain));
  }
  size_t common = paths[0].size();
  for (const auto& p : paths) {
    size_t k = 0;
    while (k < common && k < p.size() && p[k] == paths[0][k]) ++k;
    common = k;
  }
  // paths[*][common - 1] is the lowest common ancestor
  std::map<const aiNode*, bool> member;
  for (const auto& p : paths)
    for (size_t k = common - 1; k < p.size(); ++k) member[p[k]] = true;
  Joints joints;
  std::vector<const aiNode*> stack = {paths[0][common - 1]};
  while (!stack.empty()) {
    const aiNode* n = stack.back();
    stack.pop_back();
    joints.index[n] = static_cast<int>(joints.nodes.size());
    joints.nodes.push_back(n);
    for (unsigned c = n->mNumChildren; c-- > 0;)
      if (member.count(n->mChildren[c])) stack.push_back(n->mChildren[c]);
  }
  return joints;
}

void FindMeshNodes(const aiNode* node, std::vector<const aiNode*>* mesh_node) {
  for (unsigned i = 0; i < node->mNumMeshes; ++i)
    if (node->mMeshes[i] < mesh_node->size() && (*mesh_node)[node->mMeshes[i]] == nullptr)
      (*mesh_node)[node->mMeshes[i]] = node;
  for (unsigned c = 0; c < node->mNumChildren; ++c) FindMeshNodes(node->mChildren[c], mesh_node);
}

std::vector<AnimationClip> LoadAnimations(const aiScene* scene, const Skeleton& skeleton) {
  std::vector<AnimationClip> clips;
  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* anim = scene->mAnimations[a];
    const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
    AnimationClip clip;
    clip.name = anim->mName.C_Str();
    clip.duration_s = anim->mDuration / tps;
    clip.channels.resize(skeleton.joint_count());
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      // channels of nodes outside the skeleton (and scaling keys) are not posed
      const int j = skeleton.JointIndex(ch->mNodeName.C_Str());
      if (j < 0) continue;
      AnimationClip::Channel& out = clip.channels[j];
      for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
        const aiVectorKey& key = ch->mPositionKeys[k];
        out.position_times_s.push_back(key.mTime / tps);
        out.positions.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
      }
      for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) {
        const aiQuatKey& key = ch->mRotationKeys[k];
        out.rotation_times_s.push_back(key.mTime / tps);
        out.rotations.push_back(ToEigen(key.mValue).normalized());
      }
    }
    clips.push_back(std::move(clip));
  }
  return clips;
}

}  // namespace

std::vector<int> SkinnedMesh::DominantJoint() const {
  std::vector<int> dominant(vertex_count());
  for (int i = 0; i < vertex_count(); ++i) {
    int best;
    joint_weights.col(i).maxCoeff(&best);
    dominant[i] = joint_indices(best, i);
  }
  return dominant;
}

namespace {

template <typename T>
T Interpolate(const std::vector<double>& times, const std::vector<T>& values, double t,
              T (*mix)(const T&, const T&, double)) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  if (it == times.begin()) return values.front();
  if (it == times.end()) return values.back();
  const size_t k = static_cast<size_t>(it - times.begin());
  const double span = times[k] - times[k - 1];
  const double u = span > 0 ? (t - times[k - 1]) / span : 0.0;
  return mix(values[k - 1], values[k], u);
}

Eigen::Vector3d Lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) {
  return a + u * (b - a);
}
Eigen::Quaterniond Slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) {
  return SlerpShortest(a, b, u);
}

}  // namespace

SkeletonPose AnimationClip::Sample(const Skeleton& skeleton, double t_s) const {
  SkeletonPose pose = skeleton.RestPose();
  const double t = std::clamp(t_s, 0.0, std::max(0.0, duration_s));
  const size_t n = std::min(channels.size(), pose.rotation.size());
  for (size_t j = 0; j < n; ++j) {
    const Channel& c = channels[j];
    if (!c.positions.empty())
      pose.translation[j] = Interpolate(c.position_times_s, c.positions, t, &Lerp);
    if (!c.rotations.empty())
      pose.rotation[j] = Interpolate(c.rotation_times_s, c.rotations, t, &Slerp);
  }
  return pose;
}

namespace {

// the scene of the file at `path`, owned by `importer`
StatusOr<const aiScene*> ReadScene(const std::string& path, Assimp::Importer* importer) {
  POSECAST_RETURN_IF_ERROR(CheckGltfForAssimp(path));
  importer->SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, 4);
  importer->SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const aiScene* scene = importer->ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_LimitBoneWeights |
                aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr)
    return InvalidArgumentError(path + ": Assimp could not read it: " + importer->GetErrorString());
  if (scene->mNumMeshes == 0) return InvalidArgumentError(path + ": the file holds no mesh");
  return scene;
}

// the skinned triangle meshes of a scene and the nodes they hang from and name as bones
struct SkinnedParts {
  std::vector<unsigned> meshes;           // indices into scene->mMeshes
  std::vector<const aiNode*> mesh_node;   // per scene mesh, the node it hangs from
  std::vector<const aiNode*> bone_nodes;  // the node of every bone of every skinned mesh
};

bool AllFinite(const aiMatrix4x4& m) {
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c)
      if (!std::isfinite(m[r][c])) return false;
  return true;
}

StatusOr<SkinnedParts> FindSkinnedParts(const aiScene* scene, const std::string& path) {
  SkinnedParts parts;
  parts.mesh_node.assign(scene->mNumMeshes, nullptr);
  FindMeshNodes(scene->mRootNode, &parts.mesh_node);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh->mNumBones == 0 || !(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    parts.meshes.push_back(m);
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      if (!AllFinite(mesh->mBones[b]->mOffsetMatrix))
        return InvalidArgumentError(path + ": mesh '" + mesh->mName.C_Str() + "' bone '" +
                                    mesh->mBones[b]->mName.C_Str() +
                                    "' has a non-finite inverse bind matrix");
      const aiNode* node = scene->mRootNode->FindNode(mesh->mBones[b]->mName);
      if (node == nullptr)
        return InvalidArgumentError(path + ": mesh '" + mesh->mName.C_Str() + "' has bone '" +
                                    mesh->mBones[b]->mName.C_Str() +
                                    "' that names no node of the hierarchy");
      parts.bone_nodes.push_back(node);
    }
  }
  if (parts.meshes.empty())
    return InvalidArgumentError(path + ": expected a skinned mesh (a mesh with bones), found " +
                                std::to_string(scene->mNumMeshes) + " mesh(es) without bones");
  return parts;
}

// the joint a bone drives (every bone names a node of the hierarchy, FindSkinnedParts checked)
int BoneJoint(const aiScene* scene, const Joints& joints, const aiBone* bone) {
  return joints.index.at(scene->mRootNode->FindNode(bone->mName));
}

// names, parents and rest transforms of the joints; root_parent is left to the normalisation
Skeleton BuildSkeleton(const Joints& joints) {
  Skeleton sk;
  for (size_t j = 0; j < joints.nodes.size(); ++j) {
    const aiNode* node = joints.nodes[j];
    sk.joint_names.push_back(node->mName.C_Str());
    sk.parents.push_back(j == 0 ? -1 : joints.index.at(node->mParent));
    Eigen::Vector3d t, s;
    Eigen::Quaterniond r;
    Decompose(ToEigen(node->mTransformation), &t, &r, &s);
    sk.rest_translation.push_back(t);
    sk.rest_rotation.push_back(r);
    sk.rest_scale.push_back(s);
  }
  return sk;
}

// The bind spaces of the skinned meshes. A second primitive may use a bind space that differs
// from the first one's by a common transform A; its vertices are moved into the first's.
struct BindSpaces {
  std::vector<Eigen::Affine3d> inverse_bind;  // per joint, in the first primitive's bind space
  std::vector<Eigen::Affine3d> mesh_a;        // per skinned mesh, A
  Eigen::Affine3d scene_from_bind = Eigen::Affine3d::Identity();
};

// a joint no bone binds gets the bind space of the first bone (rest pose taken as bind pose);
// returns that bind space in the scene's frame
Eigen::Affine3d BindUnboundJoints(const Joints& joints, const std::vector<bool>& has_offset,
                                  std::vector<Eigen::Affine3d>* inverse_bind) {
  const int n_joints = static_cast<int>(joints.nodes.size());
  int first_bone = 0;
  while (!has_offset[first_bone]) ++first_bone;
  const Eigen::Affine3d scene_from_bind =
      SceneGlobal(joints.nodes[first_bone]) * (*inverse_bind)[first_bone];
  for (int j = 0; j < n_joints; ++j)
    if (!has_offset[j])
      (*inverse_bind)[j] = SceneGlobal(joints.nodes[j]).inverse() * scene_from_bind;
  return scene_from_bind;
}

StatusOr<BindSpaces> FindBindSpaces(const aiScene* scene, const SkinnedParts& parts,
                                    const Joints& joints, const std::string& path) {
  const int n_joints = static_cast<int>(joints.nodes.size());
  BindSpaces bind;
  std::vector<bool> has_offset(n_joints, false);
  bind.inverse_bind.assign(n_joints, Eigen::Affine3d::Identity());
  bind.mesh_a.assign(parts.meshes.size(), Eigen::Affine3d::Identity());
  for (size_t s = 0; s < parts.meshes.size(); ++s) {
    const aiMesh* mesh = scene->mMeshes[parts.meshes[s]];
    // A from the joints an earlier primitive bound already, the same for all of them
    bool a_known = false;
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiBone* bone = mesh->mBones[b];
      const int j = BoneJoint(scene, joints, bone);
      if (!has_offset[j]) continue;
      const Eigen::Affine3d offset = ToEigen(bone->mOffsetMatrix);
      if (!a_known) {
        bind.mesh_a[s] = bind.inverse_bind[j].inverse() * offset;
        a_known = true;
      } else if (!ApproxEqual(bind.inverse_bind[j] * bind.mesh_a[s], offset)) {
        return UnsupportedError(path + ": mesh '" + mesh->mName.C_Str() + "' binds joint '" +
                                bone->mName.C_Str() +
                                "' with an inverse bind matrix that differs from the other "
                                "primitives' by more than one common transform");
      }
    }
    const Eigen::Affine3d a_inv = bind.mesh_a[s].inverse();
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiBone* bone = mesh->mBones[b];
      const int j = BoneJoint(scene, joints, bone);
      if (has_offset[j]) continue;
      bind.inverse_bind[j] = ToEigen(bone->mOffsetMatrix) * a_inv;
      has_offset[j] = true;
    }
  }
  bind.scene_from_bind = BindUnboundJoints(joints, has_offset, &bind.inverse_bind);
  return bind;
}

// the joint an unweighted vertex follows: the nearest joint above its mesh node, else the root
int FallbackJoint(const aiNode* mesh_node, const Joints& joints) {
  for (const aiNode* n = mesh_node; n != nullptr; n = n->mParent) {
    const auto it = joints.index.find(n);
    if (it != joints.index.end()) return it->second;
  }
  return 0;
}

// the four largest weights of each vertex of `mesh`, normalised, into columns base... of `out`
Status WriteWeights(const aiScene* scene, const aiMesh* mesh, const Joints& joints, int fallback,
                    size_t base, const std::string& path, SkinnedMesh* out) {
  std::vector<std::vector<std::pair<float, int>>> w(mesh->mNumVertices);
  for (unsigned b = 0; b < mesh->mNumBones; ++b) {
    const aiBone* bone = mesh->mBones[b];
    const int j = BoneJoint(scene, joints, bone);
    for (unsigned k = 0; k < bone->mNumWeights; ++k) {
      const aiVertexWeight& vw = bone->mWeights[k];
      if (!std::isfinite(vw.mWeight))
        return InvalidArgumentError(path + ": mesh '" + mesh->mName.C_Str() + "' vertex " +
                                    std::to_string(vw.mVertexId) +
                                    " has a non-finite weight for "
                                    "bone '" +
                                    bone->mName.C_Str() + "'; expected finite weights");
      if (vw.mVertexId < mesh->mNumVertices && vw.mWeight > 0)
        w[vw.mVertexId].emplace_back(vw.mWeight, j);
    }
  }
  for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
    auto& list = w[v];
    std::sort(list.begin(), list.end(),
              [](const auto& x, const auto& y) { return x.first > y.first; });
    if (list.size() > 4) list.resize(4);
    double sum = 0;
    for (const auto& p : list) sum += p.first;
    if (list.empty() || !(sum > 0)) {
      list.assign(1, {1.0f, fallback});
      sum = 1;
    }
    for (size_t k = 0; k < list.size(); ++k) {
      out->joint_indices(k, base + v) = static_cast<uint16_t>(list[k].second);
      out->joint_weights(k, base + v) = static_cast<float>(list[k].first / sum);
    }
  }
  return Status::Ok();
}

// the skinned meshes merged: vertices (in the first primitive's bind space), triangles and
// four normalised weights per vertex
Status MergeMeshes(const aiScene* scene, const SkinnedParts& parts, const Joints& joints,
                   const std::vector<Eigen::Affine3d>& mesh_a, const std::string& path,
                   SkinnedMesh* out) {
  size_t n_vertices = 0, n_triangles = 0;
  for (unsigned m : parts.meshes) {
    n_vertices += scene->mMeshes[m]->mNumVertices;
    for (unsigned f = 0; f < scene->mMeshes[m]->mNumFaces; ++f)
      n_triangles += scene->mMeshes[m]->mFaces[f].mNumIndices == 3;
  }
  if (n_vertices > 0xFFFFFFFFu) return UnsupportedError(path + ": more than 2^32 vertices");
  out->bind_vertices.resize(3, static_cast<Eigen::Index>(n_vertices));
  out->triangles.resize(3, static_cast<Eigen::Index>(n_triangles));
  out->joint_indices.setZero(4, static_cast<Eigen::Index>(n_vertices));
  out->joint_weights.setZero(4, static_cast<Eigen::Index>(n_vertices));
  size_t base = 0, tri = 0;
  for (size_t s = 0; s < parts.meshes.size(); ++s) {
    const aiMesh* mesh = scene->mMeshes[parts.meshes[s]];
    const Eigen::Affine3f a = mesh_a[s].cast<float>();
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      // a NaN here would pass as a body of height -inf and be blamed on the clip much later
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return InvalidArgumentError(path + ": mesh '" + mesh->mName.C_Str() + "' vertex " +
                                    std::to_string(v) + " is at (" + std::to_string(p.x) + ", " +
                                    std::to_string(p.y) + ", " + std::to_string(p.z) +
                                    "); expected finite coordinates");
      out->bind_vertices.col(base + v) = a * Eigen::Vector3f(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k)
        out->triangles(k, tri) = static_cast<uint32_t>(base + face.mIndices[k]);
      ++tri;
    }
    const int fallback = FallbackJoint(parts.mesh_node[parts.meshes[s]], joints);
    POSECAST_RETURN_IF_ERROR(WriteWeights(scene, mesh, joints, fallback, base, path, out));
    base += mesh->mNumVertices;
  }
  return Status::Ok();
}

bool IsGltf(const std::string& ext) { return ext == ".gltf" || ext == ".glb"; }

// sets the skeleton's root_parent for a unit; returns the rest pose's height and its lowest z
double RestExtentZ(const Eigen::Matrix3d& to_z_up, const Eigen::Affine3d& above_root,
                   double metres_per_unit, SkinnedMesh* mesh, double* min_z) {
  Skeleton& sk = mesh->skeleton;
  sk.root_parent = Eigen::Affine3d(Eigen::Scaling(metres_per_unit) * to_z_up) * above_root;
  const Eigen::Matrix3Xd rest = SkinReference(*mesh, sk.RestPose());
  *min_z = rest.cols() ? rest.row(2).minCoeff() : 0.0;
  return rest.cols() ? rest.row(2).maxCoeff() - *min_z : 0.0;
}

// metres per file unit: the option when given, else the file's unit, else (or when the file's
// unit makes no human of it) the first usual unit that gives a human height
double ChooseUnit(const aiScene* scene, const std::string& ext, double metres_per_unit,
                  const Eigen::Matrix3d& to_z_up, const Eigen::Affine3d& above_root,
                  SkinnedMesh* mesh) {
  const bool gltf = IsGltf(ext);
  double unit = metres_per_unit;
  double unit_scale_factor = 0;
  const bool unit_from_file =
      gltf || ext == ".dae" ||
      (ext == ".fbx" && MetadataNumber(scene, "UnitScaleFactor", &unit_scale_factor) &&
       unit_scale_factor > 0);
  double min_z = 0;
  auto plausible = [](double h) { return h >= 1.2 && h <= 2.2; };
  if (!(unit > 0)) {
    if (ext == ".fbx" && unit_from_file) {
      unit = unit_scale_factor * 0.01;  // FBX's UnitScaleFactor is centimetres per unit
    } else if (unit_from_file) {
      unit = 1.0;  // glTF is metres; Assimp scales COLLADA to metres
    }
    // no unit in the file, or an FBX/COLLADA unit that makes no human of it (exporters often
    // write metres under a centimetre UnitScaleFactor): take a unit giving a human height
    if (!gltf && !(unit > 0 && plausible(RestExtentZ(to_z_up, above_root, unit, mesh, &min_z)))) {
      const double file_unit = unit > 0 ? unit : 1.0;
      unit = file_unit;
      for (double candidate : {1.0, 0.01, 0.001, 0.0254, 0.1, 100.0}) {
        if (plausible(RestExtentZ(to_z_up, above_root, candidate, mesh, &min_z))) {
          unit = candidate;
          break;
        }
      }
    }
  }
  return unit;
}

// normalisation: Z up, metres, then the floor at the rest pose's lowest vertex; sets the
// skeleton's root_parent and bind_to_world
void NormaliseToWorld(const aiScene* scene, const std::string& path, const MeshLoadOptions& options,
                      const Eigen::Affine3d& above_root, const Eigen::Affine3d& scene_from_bind,
                      SkinnedMesh* out) {
  const std::string ext = Lowercase(std::filesystem::path(path).extension().string());
  const Eigen::Matrix3d to_z_up = IsGltf(ext) ? YUpToZUp().toRotationMatrix() : FileToZUp(scene);
  const double unit = ChooseUnit(scene, ext, options.metres_per_unit, to_z_up, above_root, out);
  double min_z = 0;
  RestExtentZ(to_z_up, above_root, unit, out, &min_z);
  Skeleton& sk = out->skeleton;
  Eigen::Affine3d world_from_scene = sk.root_parent * above_root.inverse();
  if (options.place_on_floor) {
    sk.root_parent = Eigen::Translation3d(0, 0, -min_z) * sk.root_parent;
    world_from_scene = Eigen::Translation3d(0, 0, -min_z) * world_from_scene;
  }
  out->bind_to_world = world_from_scene * scene_from_bind;
}

}  // namespace

StatusOr<SkinnedMesh> LoadSkinnedMesh(const std::string& path, const MeshLoadOptions& options) {
  Assimp::Importer importer;
  POSECAST_ASSIGN_OR_RETURN(const aiScene* scene, ReadScene(path, &importer));
  POSECAST_ASSIGN_OR_RETURN(const SkinnedParts parts, FindSkinnedParts(scene, path));
  const Joints joints = CollectJoints(parts.bone_nodes);
  const int n_joints = static_cast<int>(joints.nodes.size());
  if (n_joints > kMaxJoints)
    return UnsupportedError(path + ": " + std::to_string(n_joints) + " joints, at most " +
                            std::to_string(kMaxJoints) + " are supported");

  SkinnedMesh out;
  out.source = path;
  out.skeleton = BuildSkeleton(joints);
  const Eigen::Affine3d above_root = joints.nodes[0]->mParent != nullptr
                                         ? SceneGlobal(joints.nodes[0]->mParent)
                                         : Eigen::Affine3d::Identity();
  POSECAST_ASSIGN_OR_RETURN(BindSpaces bind, FindBindSpaces(scene, parts, joints, path));
  out.inverse_bind = std::move(bind.inverse_bind);
  POSECAST_RETURN_IF_ERROR(MergeMeshes(scene, parts, joints, bind.mesh_a, path, &out));
  NormaliseToWorld(scene, path, options, above_root, bind.scene_from_bind, &out);
  out.animations = LoadAnimations(scene, out.skeleton);
  return out;
}

}  // namespace posecast

// Linear-blend skinning: a SkinnedMesh posed by a SkeletonPose becomes a world TriangleMesh.
//
// A posed vertex is  v' = sum_k w_k * (G_{j_k}(pose) * inverse_bind[j_k]) * v  with G the
// joint's world transform (Skeleton::GlobalTransforms, posecast frame: right-handed, Z up,
// metres, floor at z = 0 in the rest pose) and v the bind-space vertex.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/StdVector>

#include "posecast/bodies/skeleton.h"
#include "posecast/bodies/skinned_mesh.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// Skins one mesh for many poses. Construction copies what every frame needs (bind vertices,
/// weights, triangles, inverse bind matrices); Skin() is const and may be called concurrently.
class LinearBlendSkinner {
 public:
  /// Meshes with more vertices than this are skinned on several threads.
  static constexpr int kParallelThreshold = 4096;

  explicit LinearBlendSkinner(const SkinnedMesh& mesh);

  /// Writes the posed vertices (3 x N, world metres, float) into out->vertices and, when
  /// out->triangles does not already hold this mesh's triangles, copies them (3 x M). The pose
  /// must have one entry per joint. threads = 0 uses DefaultThreadCount(); meshes of at most
  /// kParallelThreshold vertices run on the calling thread. out->vertex_part is left alone.
  void Skin(const SkeletonPose& pose, TriangleMesh* out, int threads = 0) const;

  /// Per-vertex unit normals (3 x N, world frame) of a mesh this skinner produced: the
  /// normalised sum of the area-weighted normals of the triangles around each vertex.
  Eigen::Matrix3Xf VertexNormals(const TriangleMesh& posed) const;

  /// The skinning matrices G_j(pose) * inverse_bind[j] as 3x4 float [linear | translation].
  std::vector<Eigen::Matrix<float, 3, 4>, Eigen::aligned_allocator<Eigen::Matrix<float, 3, 4>>>
  SkinMatrices(const SkeletonPose& pose) const;

  int vertex_count() const { return static_cast<int>(bind_vertices_.cols()); }
  const Skeleton& skeleton() const { return skeleton_; }

 private:
  Skeleton skeleton_;
  std::vector<Eigen::Affine3d> inverse_bind_;
  Eigen::Matrix3Xf bind_vertices_;
  Eigen::Matrix<uint16_t, 4, Eigen::Dynamic> joint_indices_;
  Eigen::Matrix4Xf joint_weights_;
  Eigen::Matrix<uint32_t, 3, Eigen::Dynamic> triangles_;
};

/// A deliberately naive reference: for each vertex, in double precision on one thread,
/// sum_k w_k * (G_{j_k} * inverse_bind[j_k]) * v with the matrices composed per vertex.
/// Returns 3 x N world positions in metres. For tests and benchmarks.
Eigen::Matrix3Xd SkinReference(const SkinnedMesh& mesh, const SkeletonPose& pose);

}  // namespace posecast

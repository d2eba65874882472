// A rigged triangle mesh loaded through Assimp (glTF 2.0, FBX, COLLADA).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/bodies/skeleton.h"
#include "posecast/core/status.h"

namespace posecast {

/// A keyframed animation of the skeleton's joints, as stored in the file (CesiumMan's walk).
struct AnimationClip {
  std::string name;
  double duration_s = 0;
  /// Keyframes per joint; a joint without keys keeps its rest value.
  struct Channel {
    std::vector<double> position_times_s, rotation_times_s;
    std::vector<Eigen::Vector3d> positions;
    std::vector<Eigen::Quaterniond> rotations;
  };
  std::vector<Channel> channels;  ///< indexed by joint, size joint_count()

  /// The pose at time t (clamped to [0, duration]): linear interpolation of positions and
  /// slerp of rotations between keys, as glTF's LINEAR sampler defines.
  SkeletonPose Sample(const Skeleton& skeleton, double t_s) const;
};

/// A skinned mesh: bind-space vertices, up to four normalised joint weights per vertex, the
/// skeleton, and per-joint inverse bind matrices.
///
/// A posed vertex in the world is  sum_k w_k * (G_{j_k}(pose) * inverse_bind[j_k]) * v,
/// where G is Skeleton::GlobalTransforms (which includes root_parent).
struct SkinnedMesh {
  std::string source;                                        ///< the file it came from
  Eigen::Matrix3Xf bind_vertices;                            ///< 3 x N, bind (mesh) space
  Eigen::Matrix<uint32_t, 3, Eigen::Dynamic> triangles;      ///< 3 x M, counter-clockwise
  Eigen::Matrix<uint16_t, 4, Eigen::Dynamic> joint_indices;  ///< 4 x N
  Eigen::Matrix4Xf joint_weights;                            ///< 4 x N, each column sums to 1
  Skeleton skeleton;
  /// Per joint: the file's inverse bind matrix (bind space -> joint space at bind time). For a
  /// mesh authored in its rest pose, G(rest) * inverse_bind is the normalisation into the
  /// world frame (root_parent without the file's own ancestors), the same for every joint.
  std::vector<Eigen::Affine3d> inverse_bind;
  /// World-from-bind-space at bind time: the normalisation (Z up, metres, floor) applied to
  /// bind_vertices. Equals G_j(rest) * inverse_bind[j] for every joint when the file's rest
  /// pose (node transforms) is its bind pose.
  Eigen::Affine3d bind_to_world = Eigen::Affine3d::Identity();
  std::vector<AnimationClip> animations;

  int vertex_count() const { return static_cast<int>(bind_vertices.cols()); }
  int triangle_count() const { return static_cast<int>(triangles.cols()); }
  /// For each vertex, the joint with the largest weight.
  std::vector<int> DominantJoint() const;
};

/// Options for LoadSkinnedMesh.
struct MeshLoadOptions {
  /// Translate so the lowest vertex of the rest pose lies on z = 0 (posecast's floor).
  bool place_on_floor = true;
  /// Metres per file unit; 0 = infer from the format's metadata (glTF is metres, FBX carries
  /// UnitScaleFactor) and, failing that, from a plausible human height.
  double metres_per_unit = 0;
};

/// Loads a rigged mesh with Assimp and normalises it to the posecast world frame (right-handed,
/// Z up, metres, floor at z = 0). All primitives of all skinned meshes are merged into one.
/// Errors name the file and what was expected (no mesh, no skin, more than 65535 joints...).
StatusOr<SkinnedMesh> LoadSkinnedMesh(const std::string& path, const MeshLoadOptions& options = {});

}  // namespace posecast

// A joint hierarchy with a rest pose, and forward kinematics.
//
// Joints are stored parents-first (parents[i] < i), so one pass over the arrays evaluates
// global transforms. Local transforms are T * R * S relative to the parent joint; the root's
// parent is `root_parent`, which holds everything above the root joint in the source file
// (armature nodes, unit scale) and the normalisation into the posecast world frame
// (right-handed, Z up, metres, floor at z = 0).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace posecast {

/// Per-joint local rotation and translation (relative to the parent joint). Scale is not posed:
/// it stays the skeleton's rest scale.
struct SkeletonPose {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;
};

/// A rig's joints, their rest pose and the transform that places the root in the world.
struct Skeleton {
  std::vector<std::string> joint_names;
  std::vector<int> parents;                       ///< -1 for a root; parents[i] < i
  std::vector<Eigen::Quaterniond> rest_rotation;  ///< local rest rotation
  std::vector<Eigen::Vector3d> rest_translation;  ///< local rest translation, file units
  std::vector<Eigen::Vector3d> rest_scale;        ///< local rest scale (usually 1)
  /// World-from-root-parent: ancestors of the root joint and the normalisation to the posecast
  /// world frame (may contain a uniform unit scale).
  Eigen::Affine3d root_parent = Eigen::Affine3d::Identity();

  int joint_count() const { return static_cast<int>(joint_names.size()); }
  /// Index of the joint with this exact name, or -1.
  int JointIndex(const std::string& name) const;
  /// The rest pose as a SkeletonPose.
  SkeletonPose RestPose() const;

  /// World transforms (posecast frame, metres) of every joint for a pose; pose arrays must have
  /// joint_count() entries. Each transform maps joint-local coordinates to world.
  std::vector<Eigen::Affine3d> GlobalTransforms(const SkeletonPose& pose) const;
  /// World positions of every joint for a pose, metres.
  std::vector<Eigen::Vector3d> JointPositions(const SkeletonPose& pose) const;
};

}  // namespace posecast

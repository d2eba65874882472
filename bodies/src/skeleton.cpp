#include "posecast/bodies/skeleton.h"

#include "posecast/core/status.h"

namespace posecast {

int Skeleton::JointIndex(const std::string& name) const {
  for (int i = 0; i < joint_count(); ++i)
    if (joint_names[i] == name) return i;
  return -1;
}

SkeletonPose Skeleton::RestPose() const {
  SkeletonPose pose;
  pose.rotation = rest_rotation;
  pose.translation = rest_translation;
  return pose;
}

std::vector<Eigen::Affine3d> Skeleton::GlobalTransforms(const SkeletonPose& pose) const {
  const int n = joint_count();
  POSECAST_CHECK(static_cast<int>(pose.rotation.size()) == n);
  POSECAST_CHECK(static_cast<int>(pose.translation.size()) == n);
  POSECAST_CHECK(static_cast<int>(parents.size()) == n);
  POSECAST_CHECK(static_cast<int>(rest_scale.size()) == n);
  std::vector<Eigen::Affine3d> global(n);
  for (int i = 0; i < n; ++i) {
    // local = T * R * S, composed directly into the matrix
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.linear() = pose.rotation[i].normalized().toRotationMatrix() * rest_scale[i].asDiagonal();
    local.translation() = pose.translation[i];
    const int p = parents[i];
    POSECAST_CHECK(p < i);
    global[i] = (p < 0 ? root_parent : global[p]) * local;
  }
  return global;
}

std::vector<Eigen::Vector3d> Skeleton::JointPositions(const SkeletonPose& pose) const {
  const std::vector<Eigen::Affine3d> global = GlobalTransforms(pose);
  std::vector<Eigen::Vector3d> positions(global.size());
  for (size_t i = 0; i < global.size(); ++i) positions[i] = global[i].translation();
  return positions;
}

}  // namespace posecast

// The kinematic model of the dissertation's Sec. 3.3 (Fig. 3.10, Eq. 3.20-3.26): the 14 body
// parts of the 15-joint skeleton as a tree rooted at the torso, each part's orientation relative
// to its parent a quaternion with a Gaussian factor given its parent's (gaussian_tree.h), fitted
// on a refinement database. Refining a pose keeps the evidential parts' orientations, sets the
// non-evidential ones (by default the lower arms and legs) to their most likely values, rebuilds
// the joints with the pose's own limb lengths and averages that with the pose, as the
// dissertation does.
//
// A part's orientation is the shortest rotation from the world's up axis (the floor normal, +Z)
// to the direction from its first joint to its second, as a unit quaternion (w, x, y, z) with
// w >= 0; relative to its parent: q_parent^-1 q_part. The torso's is relative to the floor.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/joints.h"
#include "posecast/core/status.h"
#include "posecast/estimators/gaussian_tree.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// One body part of Fig. 3.10 as a segment of the skeleton.
struct KinematicPart {
  BodyPart part;
  Joint from, to;  ///< the segment's joints; `from` is the parent segment's `to` or shared
  int parent;      ///< index into KinematicParts(), -1 for the torso
};

/// The 14 parts in tree order (parents first): torso, head, shoulders, arms, hips, legs.
const std::array<KinematicPart, 14>& KinematicParts();

/// Each part's orientation relative to its parent (unit quaternions, w >= 0), in
/// KinematicParts() order. A zero-length segment takes the parent's direction.
std::array<Eigen::Vector4d, 14> RelativeOrientations(const Pose15& pose);

/// The pose with the given relative orientations, the segment lengths of `lengths_from` and its
/// hip centre: the inverse of RelativeOrientations for the same pose.
Pose15 PoseFromOrientations(const std::array<Eigen::Vector4d, 14>& relative,
                            const Pose15& lengths_from);

struct KinematicOptions {
  /// Parts whose orientation is inferred, not read from the pose (the dissertation's lower arms
  /// and legs).
  std::vector<BodyPart> non_evidential = {BodyPart::kLeftLowerArm, BodyPart::kRightLowerArm,
                                          BodyPart::kLeftLowerLeg, BodyPart::kRightLowerLeg};
  double ridge = 1e-6;  ///< keeps the factors' covariances positive definite
};

class KinematicModel {
 public:
  /// Eq. (3.24) on the refinement database's poses. Fails on fewer than 2 poses.
  static StatusOr<KinematicModel> Fit(const std::vector<Pose15>& poses,
                                      const KinematicOptions& options = {});
  static StatusOr<KinematicModel> FromTree(GaussianTree tree, const KinematicOptions& options);

  /// Eq. (3.26) and the averaging: the refined pose of an estimate.
  Pose15 Refine(const Pose15& estimate) const;
  /// The kinematic pose alone (before the averaging).
  Pose15 MostLikelyPose(const Pose15& estimate) const;

  const GaussianTree& tree() const { return tree_; }
  const KinematicOptions& options() const { return options_; }

 private:
  GaussianTree tree_;
  KinematicOptions options_;
  std::array<bool, 14> evidential_{};
};

}  // namespace posecast

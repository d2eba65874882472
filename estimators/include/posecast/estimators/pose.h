// Poses, feature matrices and per-frame metadata shared by posecast's pose estimators.
//
// A pose is the 15 ground-truth joints of posecast/core/joints.h in ITOP order, world metres
// (the same type as bodies' JointPositions15, so ground truth passes in unchanged). A training
// set holds one feature row, one pose and one metadata record per frame.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/joints.h"

namespace posecast {

/// The 15 joints of one frame, world metres, ITOP order. Identical to JointPositions15.
using Pose15 = std::array<Eigen::Vector3d, kJointCount>;

/// N x D feature matrix, one frame per row, row-major so that a row (one frame's feature) is
/// contiguous: rows append cheaply, are written to model files as they are, and the k-NN
/// distance product Q * F^T reads both operands along rows.
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Every joint kJointOcclusionUnknown.
inline std::array<uint8_t, kJointCount> UnknownJointOcclusion() {
  std::array<uint8_t, kJointCount> a;
  a.fill(kJointOcclusionUnknown);
  return a;
}

/// Where a frame came from; the protocols of protocols.h split on these fields.
struct FrameMetadata {
  std::string sequence;  ///< sequence id, e.g. the generated sequence folder's name
  int frame = 0;         ///< frame index within the sequence
  std::string action;    ///< action label of the clip, e.g. "walk"
  std::string body;      ///< body name, e.g. "quaternius-human-male"
  std::string clip;      ///< motion clip name, e.g. "131_01"
  /// Share of the body's pixels that occluders hide in this frame (the simulation's measured
  /// occluded fraction); NaN = not known (e.g. a generated dataset's frame).
  double occluded_fraction = std::nan("");
  /// The occluded fraction a scenario's occlusion block aimed at; NaN = none.
  double occlusion_target = std::nan("");
  /// Per joint (ITOP order): why it is or is not seen, the scenarios' JointOcclusion value
  /// (0 visible, 1 hidden by an occluder, 2 hidden by the body itself, 3 out of view), or
  /// kJointOcclusionUnknown.
  std::array<uint8_t, kJointCount> joint_occlusion = UnknownJointOcclusion();
};

/// Features, poses and metadata of N frames: features.rows() == poses.size() == meta.size()
/// (meta may also be empty when no protocol needs it).
struct TrainingSet {
  FeatureMatrix features;
  std::vector<Pose15> poses;
  std::vector<FrameMetadata> meta;

  size_t size() const { return poses.size(); }
  int dimension() const { return static_cast<int>(features.cols()); }
};

/// The frames of `set` listed in `rows`, in that order (meta too when the set has it).
TrainingSet SelectRows(const TrainingSet& set, const std::vector<int>& rows);

/// The mean of poses[indices[0..]], joint by joint; indices must be non-empty and in range.
Pose15 MeanPose(const std::vector<Pose15>& poses, const std::vector<int>& indices);

/// The mean over the 15 joints of the distance between a joint in `a` and in `b`: one frame's
/// zeta_1 when every joint is valid.
double MeanJointDistance(const Pose15& a, const Pose15& b);

/// A pose flattened to 45 values (x, y, z of joint 0, then joint 1, ...) and back.
Eigen::Matrix<double, 45, 1> FlattenPose(const Pose15& pose);
Pose15 UnflattenPose(const Eigen::Ref<const Eigen::VectorXd>& values);

}  // namespace posecast

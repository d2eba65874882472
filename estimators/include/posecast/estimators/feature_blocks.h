// Blocks of a concatenated feature and their scaling: posecast's weighted VISH (not the
// dissertation's, which concatenates the blocks as they come).
//
// VISH (Eq. 2.11) concatenates, per hierarchy node, a 308-bin VFH (PCL's bins, percentages) and
// a (2w + 1)^2 shape window (ranges in metres), so one kind of block can dominate the Euclidean
// distance that k-NN and the AMM rank by. The weighted variant scales every block so that its
// mean squared distance between random pairs of training frames is its group's weight shared
// equally among the group's blocks: with group weights (1, 1), the VFH blocks together and the
// shape blocks together each contribute half of a typical distance. The scales come from
// training frames only and are applied to training and test features alike.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// Columns [offset, offset + length) of a feature; `group` 0 = VFH, 1 = shape.
struct FeatureBlock {
  std::string name;  ///< "node 0 vfh"
  int offset = 0, length = 0;
  int group = 0;
};

/// VISH's 2 |W| blocks in feature order: per node its VFH (group 0) then its shape window
/// (group 1). Fails unless `dimension` is a whole number of nodes of 308 + (2w + 1)^2 values.
StatusOr<std::vector<FeatureBlock>> VishBlocks(int dimension, int shape_w = 8);

/// Per block, the squared distance between row a of `features` and row b of `other`.
Eigen::VectorXd BlockDistancesSq(const Eigen::Ref<const FeatureMatrix>& features, Eigen::Index a,
                                 const Eigen::Ref<const FeatureMatrix>& other, Eigen::Index b,
                                 const std::vector<FeatureBlock>& blocks);

/// Per block, the mean squared distance over `pairs` pairs of distinct rows drawn with
/// Rng(seed). Needs at least 2 rows.
StatusOr<Eigen::VectorXd> MeanPairDistancesSq(const Eigen::Ref<const FeatureMatrix>& features,
                                              const std::vector<FeatureBlock>& blocks,
                                              int pairs = 20000, uint64_t seed = 2016);

/// The scales that give block b a mean squared pair distance of group_weights[g] / (varying
/// blocks in g): sqrt of that over `mean_sq[b]`. A block constant in training (mean 0) gets
/// scale 0 (it told the training frames nothing apart) and no share; a block of a group without
/// a weight keeps scale 1.
Eigen::VectorXf EqualisingScales(const Eigen::VectorXd& mean_sq,
                                 const std::vector<FeatureBlock>& blocks,
                                 const std::vector<double>& group_weights = {1.0, 1.0});

/// One factor per column of a `dimension`-wide feature: each block's columns its block's scale,
/// columns outside every block 1.
Eigen::VectorXf BlockColumnScales(const std::vector<FeatureBlock>& blocks,
                                  const Eigen::VectorXf& scales, int dimension);

/// The set with every feature column multiplied by its factor (poses and meta as they are).
TrainingSet ScaleColumns(const TrainingSet& set, const Eigen::VectorXf& columns);

}  // namespace posecast

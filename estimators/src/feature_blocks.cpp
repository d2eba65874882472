#include "posecast/estimators/feature_blocks.h"

#include <cmath>

#include "posecast/core/rng.h"
#include "posecast/estimators/shape_feature.h"
#include "posecast/estimators/vfh.h"

namespace posecast {

StatusOr<std::vector<FeatureBlock>> VishBlocks(int dimension, int shape_w) {
  if (shape_w < 0 || shape_w > 1000)
    return InvalidArgumentError("VISH blocks: 'shape_w' must be in [0, 1000], got " +
                                std::to_string(shape_w));
  const int shape = ShapeFeatureLength(shape_w), node = kVfhBins + shape;
  if (dimension <= 0 || dimension % node != 0)
    return InvalidArgumentError("VISH blocks: " + std::to_string(dimension) +
                                " values are not a whole number of nodes of " +
                                std::to_string(node) + " (308 VFH bins + " + std::to_string(shape) +
                                " shape values)");
  std::vector<FeatureBlock> blocks;
  for (int n = 0; n < dimension / node; ++n) {
    blocks.push_back({"node " + std::to_string(n) + " vfh", n * node, kVfhBins, 0});
    blocks.push_back({"node " + std::to_string(n) + " shape", n * node + kVfhBins, shape, 1});
  }
  return blocks;
}

Eigen::VectorXd BlockDistancesSq(const Eigen::Ref<const FeatureMatrix>& features, Eigen::Index a,
                                 const Eigen::Ref<const FeatureMatrix>& other, Eigen::Index b,
                                 const std::vector<FeatureBlock>& blocks) {
  Eigen::VectorXd d(static_cast<Eigen::Index>(blocks.size()));
  for (size_t k = 0; k < blocks.size(); ++k) {
    const FeatureBlock& bl = blocks[k];
    d(static_cast<Eigen::Index>(k)) =
        (features.row(a).segment(bl.offset, bl.length) - other.row(b).segment(bl.offset, bl.length))
            .cast<double>()
            .squaredNorm();
  }
  return d;
}

StatusOr<Eigen::VectorXd> MeanPairDistancesSq(const Eigen::Ref<const FeatureMatrix>& features,
                                              const std::vector<FeatureBlock>& blocks, int pairs,
                                              uint64_t seed) {
  const Eigen::Index n = features.rows();
  if (n < 2) return InvalidArgumentError("VISH blocks: need at least 2 frames to scale by");
  if (pairs < 1) return InvalidArgumentError("VISH blocks: 'pairs' must be at least 1");
  Rng rng(seed);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(blocks.size()));
  for (int p = 0; p < pairs; ++p) {
    const Eigen::Index a = static_cast<Eigen::Index>(rng.UniformInt(static_cast<uint64_t>(n)));
    Eigen::Index b = static_cast<Eigen::Index>(rng.UniformInt(static_cast<uint64_t>(n - 1)));
    if (b >= a) ++b;
    sum += BlockDistancesSq(features, a, features, b, blocks);
  }
  return Eigen::VectorXd(sum / pairs);
}

Eigen::VectorXf EqualisingScales(const Eigen::VectorXd& mean_sq,
                                 const std::vector<FeatureBlock>& blocks,
                                 const std::vector<double>& group_weights) {
  // a block that never varies in training carries no information: scale 0, and it does not
  // take a share of its group's weight
  std::vector<int> in_group(group_weights.size(), 0);
  for (size_t k = 0; k < blocks.size(); ++k) {
    const int g = blocks[k].group;
    if (g >= 0 && g < static_cast<int>(in_group.size()) &&
        mean_sq(static_cast<Eigen::Index>(k)) > 0)
      ++in_group[g];
  }
  Eigen::VectorXf s = Eigen::VectorXf::Ones(static_cast<Eigen::Index>(blocks.size()));
  for (size_t k = 0; k < blocks.size(); ++k) {
    const int g = blocks[k].group;
    const double m = mean_sq(static_cast<Eigen::Index>(k));
    if (g < 0 || g >= static_cast<int>(in_group.size())) continue;  // outside the groups: as is
    if (!(m > 0)) {
      s(static_cast<Eigen::Index>(k)) = 0.f;
      continue;
    }
    s(static_cast<Eigen::Index>(k)) =
        static_cast<float>(std::sqrt(group_weights[g] / in_group[g] / m));
  }
  return s;
}

Eigen::VectorXf BlockColumnScales(const std::vector<FeatureBlock>& blocks,
                                  const Eigen::VectorXf& scales, int dimension) {
  Eigen::VectorXf columns = Eigen::VectorXf::Ones(dimension);
  for (size_t k = 0; k < blocks.size(); ++k)
    columns.segment(blocks[k].offset, blocks[k].length)
        .setConstant(scales(static_cast<Eigen::Index>(k)));
  return columns;
}

TrainingSet ScaleColumns(const TrainingSet& set, const Eigen::VectorXf& columns) {
  TrainingSet out;
  out.features = set.features * columns.asDiagonal();
  out.poses = set.poses;
  out.meta = set.meta;
  return out;
}

}  // namespace posecast

// The neural realisations of the action-mixture model (dissertation Sec. 4.3): NN-AMM and
// NND-AMM, built by the mapping of Sec. 4.2 (bayes_to_nn.h) and trained part by part
// (neural_net.h).
//
//   NN-AMM (Fig. 4.9-4.10): X (the feature) -> A (softmax over the N actions, p(a | x)),
//     X -> Y and A -> Y (softmax over the M key poses, p(y | a, x)). The estimate is the key
//     pose of largest p(y | x), as the AMM's Eq. (3.4). Desired values: the action of each
//     training frame and its key pose, the database pose nearest to its true pose.
//   NND-AMM (Fig. 4.11): the key poses clustered by single linkage (key_pose_clusters.h); the
//     clusters of inconsistency coefficient <= threshold become the H prototypes of a
//     hidden key-pose layer Y' (softmax: a convex combination), and the output J (the 15
//     joints, 45 linear neurons) is that combination of the prototypes: the edge Y' -> J holds
//     the prototypes and stays fixed. Desired values: the action and the joints; Y' has none.
//
// Input layer: the feature centred and projected on its first `input_components` principal
// components (LearnPca), each divided by its standard deviation, or with 0 every column
// standardised. The projection is part of the model: a query passes through it first.
// Poses are camera-frame joints (pose_model.h maps them to the world).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/byte_io.h"
#include "posecast/core/status.h"
#include "posecast/estimators/neural_net.h"
#include "posecast/estimators/pose.h"

namespace posecast {

enum class NnAmmKind : uint8_t { kNnAmm = 1, kNndAmm = 2 };
const char* NnAmmKindName(NnAmmKind kind);  ///< "nn-amm" or "nnd-amm"

struct NnAmmOptions {
  NnAmmKind kind = NnAmmKind::kNndAmm;
  /// Principal components of the input layer; 0 = the feature's own columns, standardised.
  int input_components = 256;
  /// NND-AMM's clustering-inconsistency threshold. At depth 2 a single-linkage coefficient is 0,
  /// 1/sqrt(2), or in [1/sqrt(3), 2/sqrt(3)] (key_pose_clusters.h), so every threshold below
  /// 1/sqrt(3) = 0.577 selects the same clusters. The dissertation's 0.6 lies just above it:
  /// on posecast's key poses the root's link is a chain link of coefficient 0.577, so 0.6
  /// selects the root, one prototype (measured: `posecast evaluate --experiment chapter4`,
  /// Fig. 4.20). 0.5 is the largest round value below that level.
  double threshold = 0.5;
  double joint_sigma_m = 0.05;  ///< NND-AMM's squared loss counts joint errors in these units
  double action_weight = 1.0;   ///< weight of A's cross-entropy beside the pose's loss
  NnTrainOptions train;         ///< per part; its seed and threads are set from below
  uint64_t seed = 2016;         ///< initial weights, PCA sketch, batch order
  int threads = 0;              ///< 0 = DefaultThreadCount()
};

/// What training did, for tables and logs.
struct NnAmmReport {
  int key_poses = 0;                 ///< M, the human-pose database's
  int prototypes = 0;                ///< NND-AMM's H (M for NN-AMM)
  std::vector<NnTrainReport> parts;  ///< one per part of the part sequence
  double seconds = 0;
};

class NnAmmModel {
 public:
  /// Trains on the human-pose database `poses` (the key poses), the training frames `train` and
  /// the validation frames `validation` (early stopping); all three need meta with actions.
  /// With report, what it did.
  static StatusOr<NnAmmModel> Train(const TrainingSet& poses, const TrainingSet& train,
                                    const TrainingSet& validation, const NnAmmOptions& options,
                                    NnAmmReport* report = nullptr);

  /// Camera-frame poses for the query rows (M x D features); with votes, p(a | x) per row
  /// (M x actions()).
  StatusOr<std::vector<Pose15>> Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                         int threads = 1, Eigen::MatrixXd* votes = nullptr) const;

  NnAmmKind kind() const { return kind_; }
  const std::vector<std::string>& actions() const { return actions_; }
  /// NN-AMM's key poses (Y's neurons) or NND-AMM's prototypes (Y''s).
  const std::vector<Pose15>& key_poses() const { return key_poses_; }
  double threshold() const { return threshold_; }
  int dimension() const { return static_cast<int>(mean_.size()); }
  const NeuralNet& net() const { return net_; }

  /// The model in posecast's byte layout (model_file.h, model kind 4): u8 kind; u32 actions and
  /// their names; f64 threshold; the key poses (count from the file header) as 15 x 3 f64;
  /// u32 K input components, D f32 mean, K x D f32 basis (K > 0), u32 S and S f32 input scales;
  /// then the network (NeuralNet::Put).
  void Put(ByteWriter& w) const;
  /// Reads what Put wrote for `key_poses` key poses of `dimension` values; checks every count.
  static StatusOr<NnAmmModel> Get(ByteReader& r, uint64_t key_poses, uint64_t dimension,
                                  const std::string& name);

 private:
  StatusOr<FeatureMatrix> InputLayer(const Eigen::Ref<const FeatureMatrix>& features) const;

  NnAmmKind kind_ = NnAmmKind::kNndAmm;
  std::vector<std::string> actions_;
  std::vector<Pose15> key_poses_;
  double threshold_ = 0;
  Eigen::RowVectorXf mean_;   ///< 1 x D
  FeatureMatrix basis_;       ///< K x D, empty for K = 0
  Eigen::RowVectorXf scale_;  ///< 1 x K (or 1 x D): the input layer divides by these
  NeuralNet net_;
  int x_ = -1, a_ = -1, y_ = -1, j_ = -1;  ///< the groups X, A, Y (or Y'), J (NND-AMM)
};

}  // namespace posecast

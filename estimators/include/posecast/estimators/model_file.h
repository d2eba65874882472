// Trained pose models on disk: one versioned, checksummed binary file per model.
//
// Layout (all integers little-endian, floats IEEE-754 little-endian):
//
//   offset  size  field
//   0       12    magic "POSECASTMDL\0"
//   12      4     u32 format version (kModelFileVersion)
//   16      8     u64 payload size in bytes
//   24      4     u32 CRC-32 (IEEE 802.3, as zlib's crc32) of the payload
//   28      4     u32 reserved, 0
//   32      ...   payload:
//                 str  feature name          (u32 length, then bytes; e.g. "vish")
//                 str  feature parameters    (u32 length, then bytes; the extractor's own string)
//                 u8   model kind            (1 = k-NN, 2 = SVM)
//                 u32  k                     (k-NN's k; 0 for SVM)
//                 u32  D, feature dimension
//                 u32  joints per pose       (15)
//                 u64  N                     (training frames for k-NN, prototypes for SVM)
//       k-NN:     N x D f32 features (row by row), N x 15 x 3 f64 poses (world metres);
//                 version 2 only: str k-NN index spec (KnnIndexSpec::ToString(), non-empty)
//       SVM:      N x 15 x 3 f64 prototypes (world metres), D f64 scaling offsets, D f64 scales,
//                 u64 length + bytes of libsvm's svm_save_model text
//       AMM:      (version 3) N key poses: the action-mixture model with its bagged trees,
//                 action chain and optional kinematic model, laid out in src/amm_file.h
//       NN-AMM / NND-AMM: (version 5) N key poses or prototypes: the network with its input
//                 layer, laid out in nn_amm.h (NnAmmModel::Put)
//       version 4 and later, after the model's section: u32 S, then S f32 column scales (S = D,
//                 or in version 5 S = 0 for none;
//                 PoseModel::column_scales); in version 4 a k-NN model always stores its
//                 index spec, "" for the exact search
//
// Version 5 is written only for an NN-AMM or NND-AMM (which may carry column scales too),
// version 4 only for another model with column scales (the weighted VISH of
// feature_blocks.h), version 2 only for a k-NN model with a search index, version 3 only for
// an AMM; exact k-NN and SVM models are written as version 1, byte for byte as before. The index
// itself is not stored: loading rebuilds it from the features with the recorded spec (seeded, one
// thread), which gives the same index. Files are written under a temporary name and renamed into
// place. Loading checks the size, magic, version, payload size and checksum before parsing, and
// parsing checks every length, so a damaged file gives an error naming the file and what was wrong,
// never a crash.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "posecast/core/hash.h"  // Crc32, the payload checksum
#include "posecast/core/status.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/kinematic.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/nn_amm.h"
#include "posecast/estimators/svm.h"

namespace posecast {

inline constexpr char kModelFileMagic[12] = {'P', 'O', 'S', 'E', 'C', 'A',
                                             'S', 'T', 'M', 'D', 'L', '\0'};
inline constexpr uint32_t kModelFileVersion = 5;
inline constexpr size_t kModelFileHeaderBytes = 32;
/// The largest model file LoadModel reads (4 GiB; a k-NN model of a million 1,000-value rows
/// is 4 GB): a larger file, a device or a FIFO is refused before any byte is held.
inline constexpr uint64_t kMaxModelFileBytes = uint64_t{4} << 30;

enum class ModelKind : uint8_t { kKnn = 1, kSvm = 2, kAmm = 3, kNeural = 4 };

/// A trained model with the feature it was trained on.
struct PoseModel {
  std::string feature_name;    ///< e.g. "vish", "vfh", "agex"
  std::string feature_params;  ///< the feature extractor's parameter string
  ModelKind kind = ModelKind::kKnn;
  KnnPoseEstimator knn;                           ///< used when kind == kKnn
  SvmPoseEstimator svm;                           ///< used when kind == kSvm
  std::shared_ptr<const ActionMixtureModel> amm;  ///< used when kind == kAmm
  /// With an AMM: the kinematic refinement of its estimates, or none.
  std::shared_ptr<const KinematicModel> kinematic;
  /// NN-AMM or NND-AMM (chapter 4), used when kind == kNeural.
  std::shared_ptr<const NnAmmModel> nn;
  /// Empty, or one factor per feature column applied to every feature before the estimator
  /// (training and estimating alike): the weighted VISH's block scales (feature_blocks.h).
  Eigen::VectorXf column_scales;

  int dimension() const {
    switch (kind) {
      case ModelKind::kKnn: return knn.dimension();
      case ModelKind::kSvm: return svm.dimension();
      case ModelKind::kAmm: return amm ? static_cast<int>(amm->database().features.cols()) : 0;
      case ModelKind::kNeural: return nn ? nn->dimension() : 0;
    }
    return 0;
  }
  /// Poses for each query row (M x D, as extracted: column_scales are applied here) with
  /// whichever estimator the model holds.
  StatusOr<std::vector<Pose15>> Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                         int threads = 0) const;
  /// The same, and with an AMM the action probabilities g_a(x) of Eq. (3.6) (an NN-AMM's or
  /// NND-AMM's p(a | x)) of each query in
  /// *action_votes (M x actions().size()); other models leave it 0 x 0.
  StatusOr<std::vector<Pose15>> Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                         int threads, Eigen::MatrixXd* action_votes) const;
  /// The actions an AMM, NN-AMM or NND-AMM classifies (the columns of action_votes); empty for
  /// k-NN and SVM.
  std::vector<std::string> actions() const;
};

/// The file's bytes for a model. Fails when the model is untrained.
StatusOr<std::string> SerializeModel(const PoseModel& model);
/// Parses a model from file bytes; `name` (the file's path) prefixes every error.
StatusOr<PoseModel> ParseModel(const std::string& bytes, const std::string& name);

/// Writes the model to `path` atomically.
Status SaveModel(const std::string& path, const PoseModel& model);
/// Reads a model written by SaveModel.
StatusOr<PoseModel> LoadModel(const std::string& path);

}  // namespace posecast

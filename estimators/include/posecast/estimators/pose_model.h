// Training a pose model on a feature and estimating with it: what `posecast train`,
// `posecast estimate`, the plug-in's estimate() and the experiments share.
//
// A model learns camera-frame joints (x right, y down, z forward, metres): the features
// describe the body as the sensor sees it and do not know where in the world the person
// stands, so an estimate is mapped to the world with the frame's camera pose,
// X = R^T X_c + C (Eq. (2.9)).
#pragma once

#include <memory>
#include <string>

#include "posecast/core/depth_image.h"
#include "posecast/core/status.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// A model choice "FEATURE:MODEL", parsed once: FEATURE a feature spec (VISH, VFH, AGEX, or
/// "VISH:key=value;..."), MODEL knn, svm, amm, amm+kinematic, nn-amm or nnd-amm
/// (case-insensitive), k-NN
/// optionally followed by ":INDEX", a KnnIndexSpec such as "index=hnsw;m=32" (knn_index.h).
struct ModelSpec {
  FeatureSpec feature;
  ModelKind kind = ModelKind::kKnn;
  int k = 3;               ///< k-NN's k
  KnnIndexSpec knn_index;  ///< k-NN's search; the exact default unless ":INDEX" is given
  bool kinematic = false;  ///< amm+kinematic: the AMM refined by the kinematic model
  AmmOptions amm;          ///< the AMM's parameters (Sec. 3.4.1's values by default)
  /// NN-AMM / NND-AMM (chapter 4): kind kNeural, nn.kind which of the two. They draw the
  /// same three databases as the AMM: key poses, validation (the refinement share) and training.
  NnAmmOptions nn;
  /// The AMM's databases (Sec. 3.4): of the training frames, these fractions go to the
  /// human-pose, refinement and action databases (the dissertation's 20 : 30 : 40), drawn at
  /// random with amm.seed.
  double pose_fraction = 2.0 / 9, refinement_fraction = 3.0 / 9;
  /// The weighted VISH (feature_blocks.h) for the distance-based models (k-NN, AMM): the
  /// blocks scaled from the training frames so that VFH : shape contribute alpha : 1 of a
  /// typical distance. 0 = the dissertation's plain concatenation. The default 0.5 is the
  /// alpha `posecast evaluate --experiment vish` chose on a validation fifth of the default
  /// scenario's training frames. Ignored for VFH, AGEX and SVM (libsvm scales every column).
  double vish_alpha = 0.5;

  /// Parses "VISH:knn", "vfh:svm", "VISH:splits=3x2:knn", "VISH:knn:index=ivf;nprobe=8"; the
  /// feature's and the index's parameters are checked too. The message names the part that is
  /// wrong.
  static StatusOr<ModelSpec> Parse(const std::string& text, int k = 3);
  /// "knn", "svm", "amm", "amm+kinematic", "nn-amm" or "nnd-amm".
  const char* model_name() const;
};

/// Trains one model on a training set of the feature `feature`; the model records the feature's
/// canonical parameters (every key explicit, see feature.h) and, with spec.vish_alpha, the
/// block scales learned from `set`. An AMM needs the set's meta (action labels, sequences and
/// frame numbers).
StatusOr<PoseModel> TrainPoseModel(const TrainingSet& set, const ModelSpec& spec,
                                   const FeatureSpec& feature, const SvmOptions& svm = {});
/// The weighted VISH's column scales for a VISH feature of `params` (its canonical parameter
/// string, for shape_w) learned from `features`: VishBlocks, MeanPairDistancesSq (pairs drawn
/// with `seed`; models use the fixed default) and EqualisingScales with group weights
/// (alpha, 1), one factor per column.
StatusOr<Eigen::VectorXf> VishColumnScales(const Eigen::Ref<const FeatureMatrix>& features,
                                           const std::string& params, double alpha,
                                           uint64_t seed = 2016);
/// The feature a model was trained with, as recorded in its file; parameters written before the
/// organised-image default are read as the k-d tree path they meant (LegacyFeatureParams).
StatusOr<FeatureSpec> ModelFeatureSpec(const PoseModel& model);
/// The extractor a model was trained with.
StatusOr<std::unique_ptr<FeatureExtractor>> ModelFeatureExtractor(const PoseModel& model);
/// The feature of one frame for `model`, checked as every estimate checks it: NoPerson when the
/// pre-processed cloud is no person (CheckPersonCloud, whether or not the feature could be
/// computed), else the extractor's own failure, else InvalidArgument when its size is not the
/// model's dimension.
StatusOr<Eigen::VectorXf> ExtractForEstimate(const PoseModel& model,
                                             const FeatureExtractor& extractor,
                                             const DepthImage& input);
/// The model's camera-frame estimate for one frame, mapped to the world with the frame's camera.
/// With an AMM and `action_votes`, also g_a(x) per action (PoseModel::actions()); other models
/// leave it empty.
StatusOr<Pose15> EstimateWorldPose(const PoseModel& model, const FeatureExtractor& extractor,
                                   const DepthImage& input,
                                   Eigen::VectorXd* action_votes = nullptr);

}  // namespace posecast

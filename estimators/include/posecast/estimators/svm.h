// SVM pose estimation (dissertation Sec. 2.3.3): training poses are clustered by k-means into
// pose prototypes, a multi-class SVM learns to map a feature to its frame's prototype, and the
// predicted prototype is the pose estimate.
//
// The SVM is libsvm's C-SVC (one-against-one multi-class) with an RBF kernel
// K(x, y) = exp(-gamma ||x - y||^2). Features are scaled per dimension to [0, 1] with the
// training set's minimum and maximum (libsvm's recommended svm-scale step; a dimension that is
// constant in training maps to 0). Defaults: C = 10, gamma = 1 / D (libsvm's own default
// gamma), so a scaled feature's squared distance of about D/6 between random frames gives
// kernel values that are neither all 0 nor all 1. libsvm's console output is switched off.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/kmeans.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// The dissertation's prototype count.
inline constexpr int kDissertationPrototypeCount = 1500;

/// Prototypes for N training frames: min(1500, max(2, N / 4)). The dissertation clustered about
/// 6,600 training frames (80% of 8,200) into 1,500 prototypes, about 4.4 frames per class; N / 4
/// keeps that ratio on smaller sets, so each class still has several members to learn from and
/// the quantisation error stays comparable, and 1,500 caps it as in the dissertation.
int DefaultPrototypeCount(size_t training_frames);

struct SvmOptions {
  int prototypes = 0;       ///< k-means clusters, 0 = DefaultPrototypeCount(N)
  double c = 10;            ///< C-SVC penalty
  double gamma = 0;         ///< RBF width on scaled features, 0 = 1 / D
  double tolerance = 1e-3;  ///< libsvm's stopping tolerance eps
  double cache_mb = 200;    ///< libsvm's kernel cache
  KMeansOptions kmeans;     ///< seed and iterations of the prototype clustering
};

/// A trained SVM pose model.
class SvmPoseEstimator {
 public:
  SvmPoseEstimator();
  ~SvmPoseEstimator();
  SvmPoseEstimator(SvmPoseEstimator&&) noexcept;
  SvmPoseEstimator& operator=(SvmPoseEstimator&&) noexcept;

  /// Clusters the poses into prototypes, scales the features and trains the SVM. Fails when
  /// fewer than 2 frames are given, the counts differ, a value is not finite, or libsvm rejects
  /// the parameters (the message names the option).
  static StatusOr<SvmPoseEstimator> Train(const FeatureMatrix& features,
                                          const std::vector<Pose15>& poses,
                                          const SvmOptions& options = {});

  /// Rebuilds a model from its saved parts (model_file.h): prototypes (world metres), the
  /// per-dimension scaling (scaled = (x - offset) * scale) and libsvm's model text.
  static StatusOr<SvmPoseEstimator> FromParts(std::vector<Pose15> prototypes,
                                              Eigen::VectorXd offset, Eigen::VectorXd scale,
                                              const std::string& libsvm_model_text);

  /// The prototype index predicted for each query row (M x D).
  StatusOr<std::vector<int>> Classify(const Eigen::Ref<const FeatureMatrix>& queries,
                                      int threads = 0) const;
  /// The predicted prototype pose for each query row (M x D), world metres.
  StatusOr<std::vector<Pose15>> Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                         int threads = 0) const;

  int dimension() const;
  const std::vector<Pose15>& prototypes() const;
  const Eigen::VectorXd& offset() const;
  const Eigen::VectorXd& scale() const;
  /// libsvm's own text serialisation of the trained model (svm_save_model's format).
  const std::string& libsvm_model_text() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posecast

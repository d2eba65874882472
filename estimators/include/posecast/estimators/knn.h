// k-nearest-neighbour pose estimation (dissertation Sec. 2.3.2): the k training features nearest
// to a query feature (Euclidean) vote with their poses, averaged joint by joint.
//
// The search is exact and deterministic. Squared distances are first computed for a block of
// queries at once as ||q||^2 + ||f||^2 - 2 q.f, the q.f part being one float matrix product
// Q * F^T split over database chunks on ParallelFor; the k-th smallest value is found by partial
// selection, every row within a rounding-error bound of it is re-scored exactly in double
// precision (the same per-pair sum the brute-force reference uses), and ties are broken by the
// lower training index. The result therefore equals NearestNeighboursBruteForce bit for bit.
//
// A model may instead search a KnnIndex (knn_index.h: faiss flat, float16, HNSW, IVF, IVF-PQ,
// optionally after PCA); the index proposes candidates and they are re-scored exactly.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/knn_index.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// One neighbour: a training row index and its exact squared Euclidean distance (feature units^2).
struct Neighbour {
  int index = -1;
  double distance_sq = 0;
};

/// Tuning of the batched search; none of these change results.
struct KnnSearchOptions {
  int threads = 0;            ///< worker threads, 0 = DefaultThreadCount()
  int query_block = 64;       ///< queries per distance-matrix block (memory: block x N floats)
  int database_chunk = 2048;  ///< minimum database rows per parallel task
};

/// The exact squared distance sum_i (a_i - b_i)^2 accumulated in double in index order.
double ExactDistanceSq(const float* a, const float* b, int dimension);

/// For every row of `queries` (M x D), the min(k, N) rows of `database` (N x D) nearest to it,
/// ascending by (distance, index). `database_norms_sq` (N values, ||f||^2 in float) may be
/// given to avoid recomputing it; pass nullptr otherwise. k must be positive, the widths
/// equal and the queries finite (checked preconditions).
std::vector<std::vector<Neighbour>> NearestNeighbours(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    int k, const KnnSearchOptions& options = {},
    const Eigen::VectorXf* database_norms_sq = nullptr);

/// The reference: a per-pair loop over all (query, row) pairs with ExactDistanceSq, one thread.
std::vector<std::vector<Neighbour>> NearestNeighboursBruteForce(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    int k);

/// For every row of `queries` (M x D), the min(k, distinct candidates) rows of `candidates[r]`
/// (indices into `database`, N x D; -1 and repeats ignored) nearest to it by ExactDistanceSq,
/// ascending by (distance, index): how an index's proposals become exact neighbours.
std::vector<std::vector<Neighbour>> RescoreCandidates(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    const std::vector<std::vector<int>>& candidates, int k);

/// A trained k-NN pose model: the training features and poses, k, and the search index.
class KnnPoseEstimator {
 public:
  KnnPoseEstimator() = default;

  /// Keeps the training set's features and poses and, unless `index` is the exact default,
  /// builds that index over the features (deterministically, on one thread). Fails when the
  /// set is empty, the feature count differs from the pose count, k is not in [1, N], a feature
  /// is not finite, or the index does not fit the data.
  static StatusOr<KnnPoseEstimator> Train(const FeatureMatrix& features,
                                          const std::vector<Pose15>& poses, int k,
                                          const KnnIndexSpec& index = {});

  /// The mean pose of the k nearest training frames of each query row (M x D, world metres).
  /// Fails when the query width differs from the model's dimension.
  StatusOr<std::vector<Pose15>> Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                         const KnnSearchOptions& options = {}) const;

  /// The neighbours behind Estimate, for inspection. With an index: the best k of the index's
  /// k * refine candidates by exact distance (approximate: a true neighbour may be missed).
  StatusOr<std::vector<std::vector<Neighbour>>> Neighbours(
      const Eigen::Ref<const FeatureMatrix>& queries, const KnnSearchOptions& options = {}) const;

  int k() const { return k_; }
  int dimension() const { return static_cast<int>(features_.cols()); }
  size_t size() const { return poses_.size(); }
  const FeatureMatrix& features() const { return features_; }
  const std::vector<Pose15>& poses() const { return poses_; }
  /// The search: the exact default, or the index as built (nlist / pq_m resolved from the data).
  const KnnIndexSpec& index_spec() const { return index_ ? index_->spec() : index_spec_; }

 private:
  FeatureMatrix features_;
  Eigen::VectorXf norms_sq_;
  std::vector<Pose15> poses_;
  int k_ = 0;
  KnnIndexSpec index_spec_;                // as asked for
  std::shared_ptr<const KnnIndex> index_;  // null for the exact search
};

}  // namespace posecast

// k-means clustering with k-means++ seeding, used to turn training poses into the SVM's class
// prototypes (dissertation Sec. 2.3.3, "the k-means algorithm [3] to find 1500 class labels").
//
// Deterministic: seeding draws from one posecast::Rng, assignment ties go to the lower centre
// index, and centres are re-averaged in point order, so the same seed gives the same bytes on
// any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"

namespace posecast {

/// N x P points, one per row (for poses: P = 45, FlattenPose's order, metres).
using PointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct KMeansOptions {
  uint64_t seed = 2016;      ///< drives the k-means++ seeding
  int max_iterations = 100;  ///< Lloyd iterations at most
  int threads = 0;           ///< for the assignment step, 0 = DefaultThreadCount()
};

struct KMeansResult {
  PointMatrix centres;          ///< k x P
  std::vector<int> assignment;  ///< per point, the index of its nearest centre
  std::vector<int> counts;  ///< points per centre (a centre may end up empty: it keeps its seed)
  int iterations = 0;       ///< Lloyd iterations run
  bool converged = false;   ///< true when an iteration changed no assignment
  double inertia = 0;       ///< sum of squared distances of points to their centres
};

/// Clusters the rows of `points` into k groups. Fails when there are no points, k is not in
/// [1, N], or a value is not finite.
StatusOr<KMeansResult> KMeans(const Eigen::Ref<const PointMatrix>& points, int k,
                              const KMeansOptions& options = {});

}  // namespace posecast

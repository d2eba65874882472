// Key-pose clustering of the NND-AMM (dissertation Sec. 4.3.3 and 4.5): the key poses of the
// human-pose database are clustered hierarchically with single linkage on the Euclidean
// distance ("the shortest distance between elements from each of the two clusters"), every
// cluster gets the clustering-inconsistency coefficient of Eq. (4.2), a breadth-first traversal
// from the root selects the clusters whose coefficient is at most a threshold, and each
// selected cluster's prototype (the mean of its key poses) becomes a key pose of the NND-AMM.
//
// Conventions follow MATLAB's linkage / inconsistent and scipy.cluster.hierarchy: n points give
// n - 1 merges; cluster ids 0..n-1 are the points and merge i creates cluster n + i; merges are
// in non-decreasing distance. Everything is deterministic and independent of the thread count.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"

namespace posecast {

/// A single-linkage dendrogram in the layout of scipy's linkage matrix.
struct Linkage {
  struct Merge {
    int a = 0, b = 0;     ///< the merged cluster ids, a < b
    double distance = 0;  ///< the link's distance d_c: the closest pair across a and b
    int size = 0;         ///< points in the new cluster
  };
  int points = 0;             ///< n
  std::vector<Merge> merges;  ///< n - 1 of them; merge i creates cluster n + i
};

/// Single-linkage clustering of the rows of `points` (n x P; for poses P = 45, FlattenPose's
/// order, metres) on the Euclidean distance, in O(n^2 P) time and O(n P) extra memory: Prim's
/// minimum spanning tree over the implicit distance matrix (from point 0; the next point is the
/// nearest to the tree, the lowest index on ties), its edges stably sorted by distance and
/// labelled with a union-find (the new cluster's a and b are the two roots, smaller id first).
/// This is the algorithm of scipy's linkage(method='single'), so on the same distances (equal
/// up to rounding of the last bit) the merges are the same, ties included. Duplicate points
/// merge at distance 0. The distance rows are spread over `threads` threads (0 =
/// DefaultThreadCount()); the result is identical for any count. Fails when there are no points
/// or a value is not finite. One point gives no merges.
StatusOr<Linkage> SingleLinkage(const Eigen::Ref<const Eigen::MatrixXd>& points, int threads = 0);

/// The clustering-inconsistency coefficient of Eq. (4.2), (d_c - m_c) / sigma_c, of every
/// merge, as MATLAB's inconsistent(Z, depth) and scipy's inconsistent(Z, d) compute it: m_c and
/// sigma_c are the mean and the sample standard deviation (n - 1 denominator) of the distances
/// of the link and of the links below it down to `depth` levels, counting only non-singleton
/// clusters (depth 2: the link and its non-singleton children; depth 1: the link alone). A link
/// whose distances have standard deviation 0 (a link of two points, or one whose distances are
/// all equal, e.g. among duplicate points) has coefficient 0. posecast computes
/// sigma_c in two passes and takes it as 0 when all the distances are equal, where scipy's one
/// pass may leave a rounding residue; otherwise the values agree to rounding.
///
/// For single linkage a link is never shorter than its children, so every coefficient is
/// >= 0, and at depth 2 it is 0 or 1/sqrt(2) with one non-singleton child and at most
/// 2/sqrt(3) ~= 1.1547 with two (the dissertation's "only one key pose when the threshold was
/// bigger than or equal to 1.2"). Precondition: `linkage` is valid (as SingleLinkage returns)
/// and depth >= 1.
std::vector<double> InconsistencyCoefficients(const Linkage& linkage, int depth = 2);

/// The clusters of Sec. 4.3.3: a breadth-first traversal from the root (cluster 2n - 2) that
/// selects a cluster when its coefficient is <= `threshold` (its descendants are not visited)
/// and otherwise visits its two children; a single point is always selected when reached.
/// `coefficients` holds one value per merge (InconsistencyCoefficients). Each cluster is its
/// sorted point indices; clusters are ordered by their smallest point index; together they
/// partition 0..n-1.
///
/// Threshold 0 does not leave the points unclustered (unlike the dissertation's "when the
/// threshold was zero, the hierarchical-clustering method was not performed"): every link of
/// coefficient 0 — two points, duplicate points, equal distances — is still selected when
/// reached. To keep every key pose, do not cluster. A threshold >= the largest coefficient
/// (2/sqrt(3) at depth 2 always suffices) selects the root: one cluster. This is not scipy's
/// fcluster(criterion='inconsistent'), which cuts on the largest coefficient of a subtree.
/// Fails when the threshold is negative or NaN, the coefficients do not number the merges or
/// one is NaN, or the linkage is malformed.
StatusOr<std::vector<std::vector<int>>> SelectClusters(const Linkage& linkage,
                                                       const std::vector<double>& coefficients,
                                                       double threshold);

/// The cluster prototypes: H x P, row h the mean of the rows of `points` listed in
/// `clusters[h]` (summed in the listed order). Fails when a cluster is empty or names a row
/// outside `points`.
StatusOr<Eigen::MatrixXd> ClusterPrototypes(const Eigen::Ref<const Eigen::MatrixXd>& points,
                                            const std::vector<std::vector<int>>& clusters);

}  // namespace posecast

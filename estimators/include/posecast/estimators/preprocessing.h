// 3D-point-cloud pre-processing of the dissertation's Sec. 2.2.1: region-based thresholding
// (Eq. 2.2) and pseudo-residual outlier removal (Eq. 2.3-2.4).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/point_cloud.h"

namespace posecast {

/// An axis-aligned box in the world frame, metres; min <= max componentwise. Bounds are
/// inclusive.
struct WorldBox {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(-1e30f);
  Eigen::Vector3f max = Eigen::Vector3f::Constant(1e30f);

  bool Contains(const Eigen::Vector3f& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

/// Region-based thresholding, Eq. (2.2): P_A = P intersect R, R the caller's world box.
/// Keeps the order of the surviving points.
PointCloud CropToRegion(const PointCloud& cloud, const WorldBox& region);

/// Which side of the distribution of mean neighbour distances counts as an outlier.
enum class OutlierRule {
  /// Remove points whose mean distance exceeds mean + stddev_mult * sigma. This is what PCL's
  /// StatisticalOutlierRemoval does, and the only sensible reading of "outlier" for points that
  /// lie far from their neighbours; the default.
  kUpperTail,
  /// Remove points with |mean distance - mean| > stddev_mult * sigma: the literal wording of the
  /// seed's Sec. 2.3 ("deviations from the mean ... larger than one standard deviation"), which
  /// also drops the ~16% of points in the densest patches. Kept for comparison.
  kTwoSided,
};

/// Where the neighbours of Eq. (2.3) are searched.
enum class NeighbourSearch {
  /// PCL's k-d tree over the whole cloud: the exact k nearest points; the reference.
  kKdTree,
  /// The organised depth image: the k nearest among the points whose pixels lie in the
  /// (2 window_px + 1)^2 window around the point's own pixel; for a point with fewer than k such
  /// neighbours (a rim, an isolated pixel) the window doubles until it holds k or the whole
  /// image. O(N window^2), no tree. Needs the cloud's pixel indices (DepthToPointCloud and the
  /// filters keep them).
  kImageWindow,
};

/// Parameters of the pseudo-residual outlier removal (Sec. 2.2.1 and the set-up of Sec. 2.3:
/// 50 closest points, F normal, one standard deviation).
struct OutlierRemovalParams {
  int mean_k = 50;           ///< neighbours per point, not counting the point itself
  double stddev_mult = 1.0;  ///< threshold on |Z| of Eq. (2.4), in standard deviations
  OutlierRule rule = OutlierRule::kUpperTail;
  NeighbourSearch search = NeighbourSearch::kKdTree;
  int window_px = 5;  ///< kImageWindow: half-width of the pixel window

  /// Checks mean_k >= 1 and stddev_mult finite and >= 0; the message names the key.
  Status Validate() const;
};

/// The D of Eq. (2.3) for every point: the mean Euclidean distance (metres) to its mean_k
/// nearest other points, by brute force, O(N^2). Clouds with at most mean_k points use all
/// other points. A reference for tests and the benchmark.
std::vector<double> MeanNeighbourDistancesBruteForce(const PointCloud& cloud, int mean_k);

/// Pseudo-residual outlier removal, Eq. (2.3)-(2.4). With F(.) a normal distribution fitted to
/// the mean neighbour distances D (sample mean, sample standard deviation with N - 1),
/// Z = Phi^-1(F(D)) = (D - mean) / sigma, and a point is an outlier when Z > stddev_mult
/// (kUpperTail) or |Z| > stddev_mult (kTwoSided).
///
/// kUpperTail with these definitions is exactly PCL's StatisticalOutlierRemoval (setMeanK =
/// mean_k, setStddevMulThresh = stddev_mult: it also skips the query point, averages the
/// Euclidean distances of the k nearest others, uses the N - 1 standard deviation and removes
/// d > mean + mult * sigma), so that rule runs through PCL's kd-tree; kTwoSided runs the same
/// k-d tree search and thresholds here. Clouds with fewer than mean_k + 2 points are returned
/// unchanged (there is no distribution to fit). Keeps the order of the surviving points.
/// kImageWindow uses up to `threads` threads (see MeanNeighbourDistancesImageWindow).
StatusOr<PointCloud> RemoveOutliers(const PointCloud& cloud, const OutlierRemovalParams& params,
                                    int threads = 1);

/// The D of Eq. (2.3) for every point with the k nearest taken from the image window around
/// its pixel (NeighbourSearch::kImageWindow); fails when the cloud has no pixel indices. The
/// points are split between up to `threads` threads (0 = DefaultThreadCount()); each point's D
/// is found on its own, so the result is the same for any thread count.
StatusOr<std::vector<double>> MeanNeighbourDistancesImageWindow(const PointCloud& cloud, int mean_k,
                                                                int window_px, int threads = 1);
/// The same filter computed from MeanNeighbourDistancesBruteForce; O(N^2). For tests and the
/// benchmark.
StatusOr<PointCloud> RemoveOutliersBruteForce(const PointCloud& cloud,
                                              const OutlierRemovalParams& params);

/// The whole pre-processing step of Sec. 2.2.1: an optional world region, then optional outlier
/// removal.
struct PreprocessParams {
  std::optional<WorldBox> region;  ///< Eq. (2.2); none = keep every point
  bool remove_outliers = true;     ///< Eq. (2.3)-(2.4)
  OutlierRemovalParams outliers;

  Status Validate() const;
};

/// What pre-processing kept of a frame: enough to tell a person from an empty frame, a stray
/// pixel or sensor noise.
struct CloudSummary {
  int points = 0;
  /// the 2nd and 98th percentiles of the points' world x, y and z (metres): the cloud's extent
  /// without its few stray points; zero for an empty cloud
  Eigen::Vector3d low = Eigen::Vector3d::Zero(), high = Eigen::Vector3d::Zero();
};
CloudSummary SummariseCloud(const PointCloud& cloud);

/// The fewest points a pre-processed cloud may hold to be a person (a person 5 m from an
/// SR4000 still gives about a thousand).
inline constexpr int kMinPersonPoints = 50;
/// The largest robust extent of a person, metres: across (world x and y each), and in height.
inline constexpr double kMaxPersonWidthM = 3.0, kMaxPersonHeightM = 2.6;

/// Ok when `kept` can be a person's cloud; else a kNoPerson status saying what is wrong: fewer
/// than kMinPersonPoints points, or a robust extent beyond a person's. An estimate of such a
/// frame would be a confident pose of nothing.
Status CheckPersonCloud(const CloudSummary& kept);

/// CropToRegion then RemoveOutliers, as configured: P -> P_A -> P_H; `threads` as in
/// RemoveOutliers.
StatusOr<PointCloud> Preprocess(const PointCloud& cloud, const PreprocessParams& params,
                                int threads = 1);

}  // namespace posecast

// Surface normals and the viewpoint feature histogram (VFH, Rusu et al. 2010) of the
// dissertation's Sec. 2.2.3, computed with PCL behind this interface.
#pragma once

#include <Eigen/Core>
#include <string>

#include "posecast/core/status.h"
#include "posecast/estimators/point_cloud.h"

namespace posecast {

/// Number of VFH bins: 4 x 45 angle / distance bins plus 128 viewpoint bins.
constexpr int kVfhBins = 308;

/// How a point's normal neighbourhood is chosen: k nearest neighbours when k > 0, else all
/// points within radius_m. The normal is the smallest-eigenvalue eigenvector of the
/// neighbourhood's covariance (PCL NormalEstimation, the least-squares plane of Sec. 2.2.3),
/// flipped to face the viewpoint. A point with fewer than 3 neighbours gets no normal (NaN).
///
/// The seed used a 0.01 m radius. At SR4000 resolution (176 x 144, 43.6 deg: 1.1 cm pixel pitch
/// at 2.5 m) a 1 cm ball holds only the point itself. Measured on the benchmark's pre-processed
/// synthetic person at 2.5 m (4033 points; posecast_bench_features): radius 0.01 m -> mean 1.0
/// points, 100% without a normal; 0.02 m -> mean 7.2, 1.8% without; 0.03 m -> mean 16.9 but
/// only 7 at the 5% quantile (the one-pixel rims of the limbs); 0.05 m -> mean 49, smoothing
/// over the 9 cm-wide arms. The default is therefore k = 16 nearest neighbours: independent
/// of resolution and distance, always enough for a plane fit, and a median neighbourhood
/// radius of 2.6 cm (95% below 4.3 cm) at 2.5 m, i.e. the smallest ball that still fits.
struct NormalParams {
  int k = 16;            ///< neighbours including the point itself; 0 = use radius_m
  float radius_m = 0.f;  ///< ball radius, metres, when k == 0

  /// Checks exactly one of k, radius_m is positive; the message names the key.
  Status Validate() const;
  /// "k16" or "r0.03".
  std::string ToString() const;
  /// Parses ToString()'s form.
  static StatusOr<NormalParams> Parse(const std::string& text);
};

/// VFH options. PCL's VFHEstimation is used with normalize_bins = true (each of the 4 angle /
/// distance groups sums to ~100 and the 128 viewpoint bins sum to 100: bins are percentages of
/// the node's points, so a VFH does not grow with the point count), and with the distance
/// component f4 of Rusu et al. filled and normalised by the largest point-centroid distance
/// (PCL 1.13 leaves that group all zero by default; we fill it so that all 308 bins carry
/// information, as in the original VFH).
struct VfhParams {
  NormalParams normals;
  bool fill_distance_component = true;  ///< bins 135..179: point-centroid distance
};

/// Normals (3 x N, unit length, world frame) of `points` (3 x N, world frame, metres),
/// oriented towards `viewpoint` (the sensor centre C, world frame). Points without a normal get
/// a NaN column.
StatusOr<Eigen::Matrix3Xf> EstimateNormals(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                           const Eigen::Vector3f& viewpoint,
                                           const NormalParams& params);

/// Normals of an organised cloud (one with its pixel indices, as DepthToPointCloud makes it),
/// found from the depth image instead of a k-d tree: for each point, the least-squares plane
/// (smallest-eigenvalue eigenvector of the covariance) of the params.k nearest points among those
/// whose pixels lie in the (2 window_px + 1)^2 window around its own pixel (the point included;
/// with params.radius_m, every window point within the radius), oriented towards `viewpoint`.
/// A point with fewer than 3 such points gets a NaN column. 3 x N, world frame. The points are
/// split between up to `threads` threads (0 = DefaultThreadCount()); every point's normal is
/// found on its own, so the result is the same for any thread count.
StatusOr<Eigen::Matrix3Xf> EstimateNormalsImageWindow(const PointCloud& cloud,
                                                      const Eigen::Vector3f& viewpoint,
                                                      const NormalParams& params, int window_px,
                                                      int threads = 1);
/// The 308-bin VFH of `points` with the given normals (3 x N; NaN columns are skipped), seen
/// from `viewpoint` (world frame). Fewer than 3 points with normals give all zeros (the
/// empty-node rule of Sec. 4.4.1).
StatusOr<Eigen::VectorXf> ComputeVfhWithNormals(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                                const Eigen::Ref<const Eigen::Matrix3Xf>& normals,
                                                const Eigen::Vector3f& viewpoint,
                                                const VfhParams& params);

/// EstimateNormals on `points` alone, then ComputeVfhWithNormals.
StatusOr<Eigen::VectorXf> ComputeVfh(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                     const Eigen::Vector3f& viewpoint, const VfhParams& params);

}  // namespace posecast

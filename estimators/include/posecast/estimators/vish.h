// The viewpoint and shape feature histogram (VISH) of the dissertation's Sec. 2.2, Eq. (2.11):
// a VFH and a shape feature for every node of the hierarchy, concatenated in breadth-first
// node order.
#pragma once

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/hierarchy.h"
#include "posecast/estimators/point_cloud.h"
#include "posecast/estimators/vfh.h"

namespace posecast {

/// Parameters of VISH; the defaults are the seed's Sec. 2.3 set-up (h = 1, n_1 = 6 as 3 x 2,
/// w = 8) except for the normal neighbourhood (see NormalParams).
struct VishParams {
  HierarchyParams hierarchy;
  VfhParams vfh;
  int shape_w = 8;  ///< w of Eq. (2.10)
  /// Shape windows relative to the node centroid's range (ComputeShapeFeature's `relative`),
  /// posecast's variant; false = the dissertation's absolute ranges.
  bool shape_relative = false;
  /// Normals once per frame from the organised image (EstimateNormalsImageWindow over the
  /// whole cloud, every node's VFH taking its points' normals) instead of a k-d tree per node.
  /// Needs a cloud with pixel indices.
  bool frame_normals = false;
  int normals_window_px = 3;  ///< frame_normals: half-width of the pixel window
  /// The occluded VISH of Sec. 4.4.1: -1 = none; k in [0, hierarchy.LeafCount()) = the k-th
  /// node of the last level in node order (with the default 3 x 2 split, 0..5 = nodes 1..6,
  /// top-left .. bottom-right as seen from the camera) is emptied. See ComputeVish. The seed
  /// draws k uniformly per cloud; here the caller chooses it (one extractor per leaf, or k drawn
  /// from the caller's seeded generator).
  int occlude_leaf = -1;

  /// Values per node: 308 + (2w + 1)^2.
  int NodeDimension() const;
  /// |W| x NodeDimension(); 7 x (308 + 289) = 4179 by default.
  int Dimension() const;
  Status Validate() const;
};

/// F = (f(W_1), ..., f(W_|W|)) of Eq. (2.11) for a pre-processed cloud P_H (world frame) seen
/// by `camera`. f(W_i) is the node's 308-bin VFH (normals estimated on the node's own points,
/// viewpoint = camera centre) followed by its (2w + 1)^2 shape feature; a node with no points
/// gives zeros for both (Sec. 4.4.1), one with fewer than 3 normals a zero VFH. The frame
/// normals' points and then the nodes are split between up to `threads` threads (0 =
/// DefaultThreadCount()); every node fills its own part of F, so F is the same for any count.
///
/// With params.occlude_leaf = k >= 0 (Sec. 4.4.1) the hierarchy is built over the whole cloud
/// first, so the cuboids are those of the non-occluded cloud, and then the points of leaf k are
/// removed from the cloud (OccludeNode) before any normal or feature is computed: the leaf's VFH
/// and shape feature are zeros, and its ancestors' features are those of their remaining
/// points. The cloud passed in is already pre-processed, so the outlier removal saw every point.
/// What the points next to the removed cuboid see depends on the normals:
///   - per-node normals (frame_normals = false, the k-d tree path): each node's normals come
///     from its own points only. The leaves other than k keep their points, so their VFH and
///     shape features are unchanged; in an ancestor, the points beside the empty cuboid take
///     their k nearest from the remaining side only (one-sided neighbourhoods on the cut).
///   - frame normals (frame_normals = true, the organised image): the removed points leave
///     empty pixels, as if the depth frame had no reading there, so a point of any node within
///     normals_window_px pixels of a removed one fits its plane to the remaining window points
///     only. The VFH of a neighbouring leaf can therefore change (the "8-connected neighbours"
///     of Sec. 4.4.1); its shape feature, which depends on its own points alone, does not.
StatusOr<Eigen::VectorXf> ComputeVish(const PointCloud& cloud, const Camera& camera,
                                      const VishParams& params, int threads = 1);

}  // namespace posecast

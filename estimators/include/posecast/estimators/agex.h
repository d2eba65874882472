// Accumulative geodesic extrema (AGEX, Plagemann et al. 2010), the baseline feature of the
// dissertation's Sec. 2.3 (described in its Sec. 2.1: points at the longest geodesic distance
// from the centroid, found with Dijkstra's algorithm on an 8-connected pixel graph in
// O(k (8n + n log n))).
//
// Graph: one vertex per point of the (pre-processed) cloud, i.e. per surviving depth pixel; an
// edge joins 8-connected neighbouring pixels whose 3D distance is below edge_max_m, weighted by
// that distance (metres). Extraction: the source is the cloud point nearest in 3D to the
// cloud's centroid (the projected centroid can fall into a gap, e.g. between the legs); the
// first extremum is the vertex with the largest finite geodesic distance from it; each next
// extremum is the farthest vertex once all previous extrema are added as zero-distance sources
// (Plagemann's incremental scheme, so extrema spread over the limbs). Ties go to the smaller
// pixel index. Vertices not connected to the source are never extrema.
//
// The seed gives no layout of the feature beyond "a number of 3D points ... collected" whose
// "spatial ordering ... is not preserved"; Plagemann et al. go on to classify local patches at
// the extrema, which needs a trained classifier and is not part of this baseline. Our feature:
// for each extremum in the order found, (x - c_x, y - c_y, z - c_z, g), its world-frame
// position relative to the cloud centroid c (metres) and its geodesic distance g from the
// source (metres, the first Dijkstra run); 4 K values; missing extrema (a graph with fewer
// than K + 1 reachable vertices) are zeros.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/point_cloud.h"

namespace posecast {

/// AGEX parameters.
struct AgexParams {
  int num_extrema = 5;      ///< K; Plagemann et al. used 5 (head, hands, feet)
  float edge_max_m = 0.1f;  ///< longest 3D edge between neighbouring pixels, metres

  /// 4 K.
  int Dimension() const { return 4 * num_extrema; }
  Status Validate() const;
};

/// The extrema found on a cloud.
struct GeodesicExtrema {
  int source = -1;                ///< cloud column of the source vertex, -1 for an empty cloud
  std::vector<int> points;        ///< cloud columns of the extrema, in the order found (<= K)
  std::vector<float> geodesic_m;  ///< geodesic distance of each extremum from the source
};

/// Runs the extraction described in the file comment. The cloud needs pixel indices into a
/// width x height image (as DepthToPointCloud makes); fails, naming the field, otherwise.
StatusOr<GeodesicExtrema> FindGeodesicExtrema(const PointCloud& cloud, const AgexParams& params);

/// Geodesic distances (metres) from the given zero-distance sources (cloud columns) to every
/// point over the graph of the file comment; +inf where unreachable.
StatusOr<std::vector<float>> GeodesicDistances(const PointCloud& cloud,
                                               const std::vector<int>& sources,
                                               const AgexParams& params);

/// The 4 K AGEX feature of the file comment.
StatusOr<Eigen::VectorXf> ComputeAgex(const PointCloud& cloud, const AgexParams& params);

}  // namespace posecast

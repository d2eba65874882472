// Depth frames in, point clouds out: the inputs every posecast feature extractor takes.
//
// Frames (posecast/core/camera.h): the world frame is right-handed, Z up, metres; the camera
// frame has x right, y down, z forward. Depth images are row-major, i = row * width + col, row 0
// at the top, pixel (u, v) = (col, row) with (0, 0) the centre of the upper-left pixel.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/depth_image.h"
#include "posecast/core/status.h"

namespace posecast {

/// A set of 3D points, one per valid depth pixel, in the WORLD frame (metres, Z up).
/// Column i of `points` came from depth pixel `pixel_index[i]` of a width x height image
/// (-1 when the point did not come from an image); `labels` is empty or holds one label per
/// point. Filters keep the three arrays in step.
struct PointCloud {
  Eigen::Matrix3Xf points;           ///< 3 x N, world frame, metres
  std::vector<int32_t> pixel_index;  ///< N source pixels, row * width + col, or -1
  std::vector<uint8_t> labels;       ///< empty or N labels
  int width = 0, height = 0;         ///< size of the image the pixel indices refer to

  int size() const { return static_cast<int>(points.cols()); }
  bool empty() const { return points.cols() == 0; }
};

/// The points of an organised cloud (one with its pixel indices, as DepthToPointCloud and the
/// filters keep them) by pixel, for neighbour searches in image windows instead of a k-d tree.
/// Holds a pointer to the cloud, which must outlive it.
class PixelGrid {
 public:
  /// Fails when the cloud has no pixel indices or one lies outside its width x height image.
  static StatusOr<PixelGrid> Of(const PointCloud& cloud);

  /// Calls fn(j) for every point j whose pixel lies in the (2 radius + 1)^2 window around the
  /// pixel of point i (i itself included), row by row.
  template <typename Fn>
  void ForEachInWindow(int i, int radius, Fn&& fn) const {
    const int w = cloud_->width, h = cloud_->height;
    const int row = cloud_->pixel_index[i] / w, col = cloud_->pixel_index[i] % w;
    for (int r = std::max(0, row - radius); r <= std::min(h - 1, row + radius); ++r) {
      const int* line = &point_[static_cast<size_t>(r) * w];
      for (int c = std::max(0, col - radius); c <= std::min(w - 1, col + radius); ++c)
        if (line[c] >= 0) fn(line[c]);
    }
  }

 private:
  explicit PixelGrid(const PointCloud& cloud) : cloud_(&cloud) {}
  const PointCloud* cloud_;
  std::vector<int> point_;  // per pixel, row-major: the point's column, -1 = none
};

/// Back-projects every valid pixel through K^-1 (Eq. 2.8) to the camera frame, X_c =
/// depth * (K^-1 (u, v, 1)), and then to the world frame, X = R^T X_c + C (Eq. 2.9).
/// Points keep the image's row-major order. Fails (naming the field) on inconsistent sizes.
StatusOr<PointCloud> DepthToPointCloud(const DepthImage& input);

/// The points with the given column indices, in the given order, with their pixel indices and
/// labels. Indices must lie in [0, cloud.size()) (checked precondition).
PointCloud SelectPoints(const PointCloud& cloud, const std::vector<int>& indices);

/// Mean of the points (Eq. 2.7), world frame; zero for an empty cloud.
Eigen::Vector3f Centroid(const Eigen::Ref<const Eigen::Matrix3Xf>& points);

}  // namespace posecast

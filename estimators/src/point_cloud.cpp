#include "posecast/estimators/point_cloud.h"

#include <cmath>
#include <string>

namespace posecast {

StatusOr<PixelGrid> PixelGrid::Of(const PointCloud& cloud) {
  const int n = cloud.size();
  if (static_cast<int>(cloud.pixel_index.size()) != n || cloud.width <= 0 || cloud.height <= 0)
    return InvalidArgumentError(
        "the image-window search needs the cloud's pixel indices (a cloud made by "
        "DepthToPointCloud)");
  PixelGrid grid(cloud);
  grid.point_.assign(static_cast<size_t>(cloud.width) * cloud.height, -1);
  for (int i = 0; i < n; ++i) {
    const int32_t p = cloud.pixel_index[i];
    if (p < 0 || p >= static_cast<int64_t>(grid.point_.size()))
      return InvalidArgumentError("pixel index " + std::to_string(p) + " outside the " +
                                  std::to_string(cloud.width) + " x " +
                                  std::to_string(cloud.height) + " image");
    grid.point_[p] = i;
  }
  return grid;
}

StatusOr<PointCloud> DepthToPointCloud(const DepthImage& input) {
  POSECAST_RETURN_IF_ERROR(input.Validate());
  const CameraIntrinsics& k = input.camera.intrinsics;
  const Eigen::Matrix3d rt = input.camera.pose.R.transpose();
  const Eigen::Vector3d c = input.camera.pose.centre;
  int valid = 0;
  for (float d : input.depth_m) valid += (std::isfinite(d) && d > 0.f) ? 1 : 0;

  PointCloud cloud;
  cloud.width = input.width;
  cloud.height = input.height;
  cloud.points.resize(3, valid);
  cloud.pixel_index.resize(valid);
  if (!input.labels.empty()) cloud.labels.resize(valid);
  int n = 0;
  for (int row = 0; row < input.height; ++row) {
    for (int col = 0; col < input.width; ++col) {
      const int i = row * input.width + col;
      const float d = input.depth_m[i];
      if (!(std::isfinite(d) && d > 0.f)) continue;
      const Eigen::Vector3d x_cam = static_cast<double>(d) * k.Unproject(col, row);
      cloud.points.col(n) = (rt * x_cam + c).cast<float>();
      cloud.pixel_index[n] = i;
      if (!input.labels.empty()) cloud.labels[n] = input.labels[i];
      ++n;
    }
  }
  return cloud;
}

PointCloud SelectPoints(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  out.width = cloud.width;
  out.height = cloud.height;
  out.points.resize(3, static_cast<Eigen::Index>(indices.size()));
  out.pixel_index.resize(indices.size());
  const bool has_labels = !cloud.labels.empty();
  if (has_labels) out.labels.resize(indices.size());
  for (size_t j = 0; j < indices.size(); ++j) {
    const int i = indices[j];
    POSECAST_CHECK(i >= 0 && i < cloud.size());
    out.points.col(j) = cloud.points.col(i);
    out.pixel_index[j] = cloud.pixel_index.empty() ? -1 : cloud.pixel_index[i];
    if (has_labels) out.labels[j] = cloud.labels[i];
  }
  return out;
}

Eigen::Vector3f Centroid(const Eigen::Ref<const Eigen::Matrix3Xf>& points) {
  if (points.cols() == 0) return Eigen::Vector3f::Zero();
  // accumulate in double: a 25k-point sum in float loses ~1e-4 m
  return (points.cast<double>().rowwise().sum() / static_cast<double>(points.cols())).cast<float>();
}

}  // namespace posecast

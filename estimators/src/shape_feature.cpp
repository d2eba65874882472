#include "posecast/estimators/shape_feature.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "posecast/estimators/point_cloud.h"

namespace posecast {

StatusOr<Eigen::VectorXf> ComputeShapeFeature(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                              const Camera& camera, int w, bool relative) {
  if (w < 0 || w > 1000) {
    return InvalidArgumentError("shape feature: 'shape_w' must be in [0, 1000], got " +
                                std::to_string(w));
  }
  POSECAST_RETURN_IF_ERROR(camera.intrinsics.Validate().WithContext("shape feature: camera"));
  const int side = 2 * w + 1;
  Eigen::VectorXf f = Eigen::VectorXf::Zero(side * side);
  if (points.cols() == 0) return f;

  Eigen::Vector2d uv;
  double z = 0;
  const Eigen::Vector3f centroid = Centroid(points);
  if (!camera.ProjectWorld(centroid.cast<double>(), &uv, &z)) return f;
  const long u0 = std::lround(uv.x()), v0 = std::lround(uv.y());
  const int width = camera.intrinsics.width, height = camera.intrinsics.height;
  const Eigen::Vector3f c = camera.pose.centre.cast<float>();
  const float centroid_range = (centroid - c).norm();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d x = points.col(i).cast<double>();
    if (!camera.ProjectWorld(x, &uv, &z)) continue;
    const long u = std::lround(uv.x()), v = std::lround(uv.y());
    if (u < 0 || v < 0 || u >= width || v >= height) continue;  // outside the sensor's image
    const long du = u - u0, dv = v - v0;
    if (du < -w || du > w || dv < -w || dv > w) continue;
    const float range = (points.col(i) - c).norm();
    float& pixel = f[(du + w) * side + (dv + w)];
    if (pixel == 0.f || range < pixel) pixel = range;
  }
  if (relative)
    for (Eigen::Index i = 0; i < f.size(); ++i)
      // a point a metre or more behind the centroid stays occupied (never 0, "empty")
      if (f[i] != 0.f) f[i] = std::max(1e-3f, 1.f + (centroid_range - f[i]));
  return f;
}

}  // namespace posecast

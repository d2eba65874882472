#include "posecast/core/depth_image.h"

namespace posecast {

Status DepthImage::Validate() const {
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError("depth image: 'width' and 'height' must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  const size_t n = pixel_count();
  if (depth_m.size() != n) {
    return InvalidArgumentError("depth image: 'depth_m' holds " + std::to_string(depth_m.size()) +
                                " values, expected width * height = " + std::to_string(n));
  }
  if (!labels.empty() && labels.size() != n) {
    return InvalidArgumentError("depth image: 'labels' holds " + std::to_string(labels.size()) +
                                " values, expected 0 or width * height = " + std::to_string(n));
  }
  if (camera.intrinsics.width != width || camera.intrinsics.height != height) {
    return InvalidArgumentError("depth image: camera intrinsics are " +
                                std::to_string(camera.intrinsics.width) + " x " +
                                std::to_string(camera.intrinsics.height) + ", the image is " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  POSECAST_RETURN_IF_ERROR(camera.intrinsics.Validate().WithContext("depth image: camera"));
  if (!camera.pose.R.allFinite() || !camera.pose.centre.allFinite())
    return InvalidArgumentError("depth image: camera pose must be finite");
  return Status::Ok();
}

}  // namespace posecast

// One depth image with the camera that took it: what the dataset writers write, what the
// dataset readers return and what every estimator takes.
//
// Frames (posecast/core/camera.h): the camera frame has x right, y down, z forward (metres).
// Images are row-major, i = row * width + col, row 0 at the top; pixel (u, v) = (col, row) with
// (0, 0) the centre of the upper-left pixel.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"

namespace posecast {

/// A depth image as plain arrays plus its camera.
struct DepthImage {
  int width = 0;   ///< image columns; must equal camera.intrinsics.width
  int height = 0;  ///< image rows; must equal camera.intrinsics.height
  /// Camera-frame z of each pixel's reading in metres, 0 (or non-finite) = no reading;
  /// width * height values, i = row * width + col.
  std::vector<float> depth_m;
  /// Optional per-pixel labels (the BodyPart of the return, posecast/core/joints.h, 0 = none);
  /// empty or width * height values.
  std::vector<uint8_t> labels;
  /// Intrinsics K and pose R, C of Eq. (2.8)-(2.9).
  Camera camera;

  size_t pixel_count() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }

  /// Checks the sizes against each other and the camera, and that the intrinsics are valid and
  /// the pose finite; the message starts with "depth image: " and names the field.
  Status Validate() const;
};

}  // namespace posecast

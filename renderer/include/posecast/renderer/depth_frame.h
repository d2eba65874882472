// A sensor's output frame: what the ToF model produces and the estimators consume.
//
// Buffers are row-major, i = row * width + col, row 0 at the top. Distances are metres in the
// camera frame (x right, y down, z forward; posecast/core/camera.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace posecast {

/// One depth frame as a sensor reports it.
struct DepthFrame {
  int width = 0, height = 0;
  std::vector<float> depth_m;      ///< camera-frame z of the reading, metres; 0 = invalid
  std::vector<float> range_m;      ///< radial distance of the reading, metres; 0 = invalid
  std::vector<float> amplitude;    ///< measured return amplitude, relative (1 = reference target)
  std::vector<uint8_t> valid;      ///< 1 where depth_m holds a reading, else 0
  std::vector<uint8_t> body_part;  ///< BodyPart of the return the reading came from, 0 = none
  std::vector<uint8_t> hit_kind;   ///< HitKind of that return

  size_t pixel_count() const { return static_cast<size_t>(width) * height; }
  /// Number of valid pixels.
  size_t valid_count() const;
  /// Allocates every buffer for width x height pixels, zero-filled (all invalid).
  void Resize(int width, int height);
};

}  // namespace posecast

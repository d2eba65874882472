// 8-bit RGB and 16-bit grayscale images and their PNG files.
//
// Datasets store depth as 16-bit grayscale PNGs in millimetres (depth/NNNNNN.png, 0 = no
// measurement) and previews as 8-bit RGB PNGs. Files are written atomically (a temporary name in
// the same folder, renamed when complete) and byte-identically for identical images: no time
// stamp or other varying chunk is written.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {

/// An 8-bit RGB image, row-major, 3 bytes per pixel: rgb[3 * (row * width + col) + channel],
/// row 0 at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;

  RgbImage() = default;
  /// A width x height image filled with one colour.
  RgbImage(int w, int h, uint8_t r = 0, uint8_t g = 0, uint8_t b = 0);

  size_t pixel_count() const { return static_cast<size_t>(width) * height; }
  uint8_t* at(int col, int row) { return &rgb[3 * (static_cast<size_t>(row) * width + col)]; }
  const uint8_t* at(int col, int row) const {
    return &rgb[3 * (static_cast<size_t>(row) * width + col)];
  }
};

/// A 16-bit single-channel image, row-major, i = row * width + col, row 0 at the top.
struct Gray16Image {
  int width = 0, height = 0;
  std::vector<uint16_t> pixels;

  size_t pixel_count() const { return static_cast<size_t>(width) * height; }
};

/// An 8-bit single-channel image (e.g. body-part labels), row-major, i = row * width + col.
struct Gray8Image {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
};

/// Converts metric depth (row-major, `width * height` values, metres, 0 or non-finite = none) to
/// millimetres rounded to nearest. Depths that do not fit 16 bits (above 65.535 m) or are
/// negative become 0 (no measurement) rather than a wrong saturated value.
StatusOr<Gray16Image> DepthToMillimetres(int width, int height, const std::vector<float>& depth_m);

/// Writes an 8-bit RGB PNG. Fails (naming the file) when the sizes disagree or the file cannot
/// be written; never leaves a partial file at `path`.
Status WritePngRgb8(const std::string& path, const RgbImage& image);
/// Writes a 16-bit grayscale PNG (stored big-endian as PNG requires), atomically like
/// WritePngRgb8.
Status WritePngGray16(const std::string& path, const Gray16Image& image);

/// Writes width x height 8-bit grey pixels (row-major, row 0 at the top; label images), the
/// same way: atomically, deterministic bytes, errors naming the file.
Status WritePngGray8(const std::string& path, int width, int height,
                     const std::vector<uint8_t>& pixels);

/// Reads an 8-bit PNG as RGB: gray and palette images are expanded, alpha is dropped. 16-bit
/// images are refused (use ReadPngGray16).
StatusOr<RgbImage> ReadPngRgb8(const std::string& path);
/// Reads a 16-bit grayscale PNG exactly; any other format is refused with a message naming the
/// file and the format found.
StatusOr<Gray16Image> ReadPngGray16(const std::string& path);
/// Reads an 8-bit grayscale PNG (a label image written by WritePngGray8); other kinds are an
/// error naming the file and what it found.
StatusOr<Gray8Image> ReadPngGray8(const std::string& path);

}  // namespace posecast

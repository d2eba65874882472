// Encoding the dataset's depth, label and preview images to PNG bytes in memory, with buffers that
// are reused from frame to frame, so the sequence writer's thread does no per-frame allocation and
// the compression settings are chosen in one place.
//
// The bytes depend only on the pixels and the options: no time stamp or other varying chunk is
// written. With the options {6, all filters} they are those of posecast/renderer/png_io.h's
// writers (same libpng, same settings).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {

/// Which PNG row filters libpng may choose from (it picks one per row by its heuristic).
enum class PngFilters {
  kAll,    ///< none, sub, up, average and Paeth (libpng's adaptive choice)
  kNone,   ///< rows stored unfiltered
  kUp,     ///< the row above subtracted
  kPaeth,  ///< the Paeth predictor only
};

/// Settings of the encoder.
struct PngEncodeOptions {
  /// zlib level, 0 (stored) to 9 (smallest), and the row filters. The dataset default, level 1
  /// unfiltered, is chosen by posecast_bench_writer on SR4000 frames of the default scenario:
  /// a depth and a label PNG take 0.28 ms together against 2.64 ms at libpng's usual level 6
  /// with adaptive filters, for 6.2 KiB against 5.9 KiB (the sensor noise leaves the filters
  /// nothing to predict, and unfiltered is smaller at every level). The PNGs are a few percent
  /// of a frame's bytes beside its point cloud and ITOP rows, so time decides.
  int level = 1;
  PngFilters filters = PngFilters::kNone;
};

/// Stable name of a filter choice ("all", "none", "up", "paeth").
const char* PngFiltersName(PngFilters filters);

/// Encodes 8- and 16-bit grayscale PNGs into a buffer it keeps. Not thread-safe; one per thread.
class PngEncoder {
 public:
  /// Fails (InvalidArgument) when the level is outside [0, 9].
  static StatusOr<PngEncoder> Create(const PngEncodeOptions& options = {});

  /// Encodes width x height 16-bit samples (row-major, row 0 at the top); the PNG is in bytes().
  Status EncodeGray16(int width, int height, const std::vector<uint16_t>& pixels);
  /// Encodes width x height 8-bit samples (row-major, row 0 at the top); the PNG is in bytes().
  Status EncodeGray8(int width, int height, const std::vector<uint8_t>& pixels);
  /// Encodes width x height RGB pixels (3 bytes each, row-major, row 0 at the top).
  Status EncodeRgb8(int width, int height, const std::vector<uint8_t>& rgb);
  /// The last encoded PNG.
  const std::vector<uint8_t>& bytes() const { return out_; }
  /// Writes bytes() to `path` atomically (posecast/core/atomic_file.h); errors name the path.
  Status WriteFile(const std::string& path) const;

  const PngEncodeOptions& options() const { return options_; }

 private:
  explicit PngEncoder(const PngEncodeOptions& options) : options_(options) {}
  Status Encode(int width, int height, int bit_depth, int colour_type, const uint8_t* rows,
                size_t rowbytes);

  PngEncodeOptions options_;
  std::vector<uint8_t> scratch_;  // big-endian 16-bit rows
  std::vector<uint8_t*> row_pointers_;
  std::vector<uint8_t> out_;
};

}  // namespace posecast

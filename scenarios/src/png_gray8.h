// Private: 8-bit grayscale PNG files (label images), written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {
namespace internal {

/// Writes width x height 8-bit gray pixels (row-major, row 0 at the top) to `path`.
Status WritePngGray8(const std::string& path, int width, int height,
                     const std::vector<uint8_t>& pixels);

}  // namespace internal
}  // namespace posecast

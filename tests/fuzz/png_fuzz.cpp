// PNG images (renderer/png_io.h, datasets/dataset.h): the bytes as a file, read as 16-bit depth,
// 8-bit labels and RGB, and as a sequence's depth frame (LoadDepthImage) with a 4 x 3 camera;
// then the same with every chunk's CRC-32 recomputed, so that mutations of a chunk reach the
// reader rather than stopping at libpng's CRC check.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/datasets/dataset.h"
#include "posecast/renderer/png_io.h"

namespace {

void ReadEveryWay(const std::string& bytes) {
  using posecast::fuzz::CheckErrorMessage;
  const std::string path = posecast::fuzz::WriteScratchFile(
      "depth.png", reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  CheckErrorMessage(posecast::ReadPngGray16(path).status());
  CheckErrorMessage(posecast::ReadPngGray8(path).status());
  CheckErrorMessage(posecast::ReadPngRgb8(path).status());
  posecast::Camera camera;
  camera.intrinsics.width = 4;
  camera.intrinsics.height = 3;
  camera.intrinsics.fx = camera.intrinsics.fy = 2;
  camera.intrinsics.cx = 2;
  camera.intrinsics.cy = 1.5;
  CheckErrorMessage(posecast::LoadDepthImage(path, camera).status());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ReadEveryWay(bytes);
  const std::string fixed = posecast::fuzz::WithPngChunkCrcs(bytes);
  if (fixed != bytes) ReadEveryWay(fixed);
  return 0;
}

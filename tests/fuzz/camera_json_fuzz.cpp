// A sequence's camera.json (datasets/dataset.h): LoadSequenceCamera on the bytes as a file, for
// frame 0 and for the frame the first byte names.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/datasets/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using posecast::fuzz::CheckErrorMessage;
  const std::string path = posecast::fuzz::WriteScratchFile("camera.json", data, size);
  CheckErrorMessage(posecast::LoadSequenceCamera(path, 0).status());
  if (size > 0) CheckErrorMessage(posecast::LoadSequenceCamera(path, data[0] % 8 - 1).status());
  return 0;
}

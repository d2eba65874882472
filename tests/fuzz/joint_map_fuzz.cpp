// Joint map YAML (bodies/joint_map.h): ParseJointMap on the bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/bodies/joint_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  posecast::fuzz::CheckErrorMessage(posecast::ParseJointMap(text, "fuzz.yaml").status());
  return 0;
}

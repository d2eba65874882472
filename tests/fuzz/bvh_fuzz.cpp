// BVH motion capture (bodies/bvh.h): ParseBvh on the bytes, with each way of treating frame 0.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/bodies/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  posecast::BvhParseOptions options;
  // the first byte picks the reference-frame rule, so every rule sees every clip
  const int rule = size > 0 ? data[0] % 3 : 0;
  options.reference_frame = static_cast<posecast::BvhParseOptions::ReferenceFrame>(rule);
  posecast::StatusOr<posecast::BvhClip> clip = posecast::ParseBvh(text, "fuzz.bvh", options);
  posecast::fuzz::CheckErrorMessage(clip.status());
  if (clip.ok()) (void)posecast::MeasureReferenceFrame(*clip);
  return 0;
}

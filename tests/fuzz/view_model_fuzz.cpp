// Viewpoint model files (viewpoint/view_model.h): ParseViewModel on the bytes; a model that
// parses is serialized again. As model_fuzz: the bytes as they are, and with the header's
// payload size and CRC-32 (28-byte header) made to match.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/viewpoint/view_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  posecast::fuzz::CheckErrorMessage(posecast::ParseViewModel(bytes, "fuzz.pvm").status());
  posecast::StatusOr<posecast::ViewModel> model =
      posecast::ParseViewModel(posecast::fuzz::WithPayloadChecksum(bytes, 28), "fuzz.pvm");
  posecast::fuzz::CheckErrorMessage(model.status());
  if (model.ok()) posecast::fuzz::CheckErrorMessage(posecast::SerializeViewModel(*model).status());
  return 0;
}

// Pose model files (estimators/model_file.h): ParseModel on the bytes, every kind the file can
// hold (k-NN, SVM with its libsvm text, neural net, AMM, NN-AMM, NND-AMM); a model that parses
// is serialized again. The bytes are parsed as they are (the header checks) and with the
// header's payload size and CRC-32 made to match (the payload's parser).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/estimators/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  posecast::fuzz::CheckErrorMessage(posecast::ParseModel(bytes, "fuzz.pcm").status());
  posecast::StatusOr<posecast::PoseModel> model = posecast::ParseModel(
      posecast::fuzz::WithPayloadChecksum(bytes, posecast::kModelFileHeaderBytes), "fuzz.pcm");
  posecast::fuzz::CheckErrorMessage(model.status());
  if (model.ok()) posecast::fuzz::CheckErrorMessage(posecast::SerializeModel(*model).status());
  return 0;
}

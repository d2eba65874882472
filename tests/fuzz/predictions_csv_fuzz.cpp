// Prediction files (experiments/score.h): LoadPredictions on the bytes as a file, which reads
// them as CSV (datasets/csv.h) unless they start with HDF5's signature (itop_hdf5_fuzz covers
// those).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/experiments/score.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = posecast::fuzz::WriteScratchFile("predictions.csv", data, size);
  posecast::fuzz::CheckErrorMessage(posecast::LoadPredictions(path).status());
  return 0;
}

// The resume record of a sequence folder (datasets/dataset_writer.h): progress.json and
// frames.jsonl, read by SequenceWriter::Open when it resumes. The input is progress.json, a
// line "----- frames.jsonl -----", then the journal; the writer is opened with the scenario hash
// "fuzz" that the seeds carry, and then assembles the folder as `posecast merge` would.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz_file.h"
#include "posecast/datasets/dataset_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using posecast::fuzz::CheckErrorMessage;
  std::string progress, journal;
  posecast::fuzz::SplitInput(data, size, "\n----- frames.jsonl -----\n", &progress, &journal);
  const std::filesystem::path dir = posecast::fuzz::ScratchDir();
  const std::filesystem::path part = dir / "part", out = dir / "assembled";
  std::error_code ec;
  std::filesystem::remove_all(part, ec);
  std::filesystem::remove_all(out, ec);
  std::filesystem::create_directories(part, ec);
  posecast::fuzz::WriteScratchFile(
      "part/progress.json", reinterpret_cast<const uint8_t*>(progress.data()), progress.size());
  posecast::fuzz::WriteScratchFile(
      "part/frames.jsonl", reinterpret_cast<const uint8_t*>(journal.data()), journal.size());
  posecast::SequenceWriterOptions options;
  options.depth_png = options.labels_png = false;
  options.fsync = false;
  options.meta_json = false;
  CheckErrorMessage(posecast::SequenceWriter::Assemble({part.string()}, out.string(), options)
                        .WithContext("assemble"));
  posecast::SequenceInfo info;
  info.scenario_name = "fuzz";
  info.scenario_hash = "fuzz";
  info.sequence_name = "fuzz";
  auto writer = posecast::SequenceWriter::Open(part.string(), info, options);
  CheckErrorMessage(writer.status());
  return 0;
}

// The figure of a generated dataset's occlusion (`posecast generate` draws it after the run,
// from the occlusion_summary.json the generator writes; posecast/datasets/occlusion_summary.h).
#pragma once

#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// Reads the summary at `summary_json_path` and writes a PNG of two panels to `png_path`: on
/// top the histogram of the occluded fraction over the frames (the share of frames per bin of
/// 0.05, measured beside the targets when the frames have targets), below it per body part the
/// mean hidden share and the share of frames with more than half of the part hidden. Errors
/// name the file and, for a malformed summary, the key.
Status WriteOcclusionHistogram(const std::string& summary_json_path, const std::string& png_path);

}  // namespace posecast

// The occlusion ground truth a dataset keeps per frame, and the dataset-level summary of it that
// `posecast generate` writes as DIR/occlusion_summary.json (format "posecast-occlusion-summary",
// version 1):
//
//   frames                         frames summarised (every frame of every sequence of the run,
//                                  resumed ones included)
//   frames_with_ground_truth       frames whose records carry the per-joint and per-part
//                                  occlusion (records of an older posecast carry only the
//                                  occluded fraction)
//   occluded_fraction              {bin_width 0.05, bins [[lo, hi], ...] (20 on [0, 1], the last
//                                  closed), counts, mean}: the measured fraction of the body's
//                                  pixels that occluders hide
//   target                         null when no frame has a target, else {frames, counts (the
//                                  targets' histogram on the same bins), mean,
//                                  abs_error: {within_0_01, within_0_02, within_0_05 (shares
//                                  of those frames with |measured - target| <= 0.01, 0.02,
//                                  0.05), median, p90, max}}
//   parts                          per body part (kBodyPartNames, torso .. right_lower_leg):
//                                  {frames (with pixels of the part), mean_occluded (the mean
//                                  hidden share, null without frames), more_than_half_hidden
//                                  (share of those frames with more than half of it hidden)}
//   joints                         per joint (ITOP order): {frames, visible, occluder, self,
//                                  out_of_view} (shares of the frames with ground truth)
//   occluder_kinds                 frames per occluder kind placed for a target ("none": frames
//                                  without one), keys sorted
//
// Percentiles interpolate linearly between order statistics (the median of 0.01 and 0.03 is
// 0.02). The summary is a pure function of the frames: the same frames give the same bytes.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "posecast/core/joints.h"
#include "posecast/core/status.h"

namespace posecast {

/// The occlusion ground truth of one frame as a dataset records it.
struct FrameOcclusion {
  /// The share of the body's pixels that occluders hide, [0, 1].
  double occluded_fraction = 0;
  /// The fraction the scenario's occlusion block aimed at; NaN without one.
  double occlusion_target = std::numeric_limits<double>::quiet_NaN();
  /// The occluder kind placed for the target (OccluderKindName); empty when none was.
  std::string occluder_kind;
  /// False for a record without the per-joint and per-part fields (written by a posecast
  /// before they existed): then only occluded_fraction and the joints' visibility are known.
  bool has_ground_truth = false;
  /// Per joint: JointOcclusion value, kJointOcclusionUnknown without ground truth.
  std::array<uint8_t, kJointCount> joint_occlusion;
  /// Per joint: the occluded share of its body part (JointBodyPart), NaN without ground truth.
  std::array<float, kJointCount> joint_part_occluded;
  /// Per body part (BodyPart value, [0] unused): the hidden share, NaN where the part has no
  /// pixels in the frame or without ground truth.
  std::array<float, kBodyPartCount> part_occluded;

  FrameOcclusion();
};

/// The bin of the 20 bins of 0.05 on [0, 1] that a fraction falls in: floor(f / 0.05) with a
/// 1e-9 allowance for rounding (0.15 is bin 3), clamped to [0, 19] (1 is in bin 19).
int OcclusionBin(double fraction);

/// Accumulates frames and writes occlusion_summary.json (see the top of this file).
class OcclusionSummary {
 public:
  /// Adds one frame. Its fields must be in range (as FrameRecord::Validate() checks them).
  void Add(const FrameOcclusion& frame);
  int64_t frames() const { return frames_; }
  /// The summary as JSON text (objects indented 2 spaces a level, lists of numbers on one line, a
  /// final newline).
  std::string ToJson() const;

 private:
  int64_t frames_ = 0, with_truth_ = 0;
  std::array<int64_t, 20> measured_{}, target_{};
  double measured_sum_ = 0, target_sum_ = 0;
  std::vector<double> abs_errors_;
  std::array<int64_t, kBodyPartCount> part_frames_{}, part_half_{};
  std::array<double, kBodyPartCount> part_sum_{};
  std::array<std::array<int64_t, 4>, kJointCount> joint_states_{};
  std::array<int64_t, kJointCount> joint_frames_{};
  std::map<std::string, int64_t> kinds_;
};

/// Linear interpolation between order statistics of `values` (sorted here): q in [0, 1]; NaN
/// for no values.
double Percentile(std::vector<double> values, double q);

}  // namespace posecast

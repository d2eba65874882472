// Pose-estimation error metrics of the dissertation: the average joint error zeta_1
// (Eq. (2.12), Eq. (4.5)), the average pose accuracy zeta_2 (Eq. (4.6)) and per-joint errors.
//
// A joint's error is the Euclidean distance ||j - j~||_2 in metres between its ground truth and
// its estimate. A joint counts only when its ground truth is valid (flagged valid and finite);
// N_s of Eq. (2.12) is the number of such joints in frame s, and a frame without any valid joint
// is skipped, as the dissertation ignores frames with missing ground truth.
//
// Standard deviation: the dissertation reports "errors and standard deviations" (Tables 2.2,
// 2.3) without a formula. posecast reports the population standard deviation of all the joint
// errors ||j_{s,i} - j~_{s,i}|| pooled over the frames and joints that zeta_1 averages
// (dividing by their count, not count - 1); the spread of per-frame means is given as well.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// zeta_2 is evaluated at d = 0.00, 0.01, ..., 0.50 m.
inline constexpr int kZeta2Steps = 51;
/// The threshold of zeta_2 curve point `step`, metres.
inline double Zeta2Threshold(int step) { return step / 100.0; }
/// The curve point the dissertation reports (d = 0.2 m).
inline constexpr int kZeta2ReportedStep = 20;

/// One frame to score: its ground truth and its estimate, both in the same frame (metres).
struct ScoredFrame {
  std::string sequence;
  int frame = 0;
  Pose15 truth;
  Pose15 estimate;
  std::array<bool, kJointCount> truth_valid;  ///< false: the joint has no ground truth
  /// false: the estimator gave no pose for the frame (e.g. it found no person); the frame is
  /// counted in ErrorSummary::unestimated_frames and not in the errors
  bool estimated = true;

  ScoredFrame() { truth_valid.fill(true); }
};

/// The metrics over a set of frames (one sequence, or all of them).
struct ErrorSummary {
  std::string sequence;          ///< the sequence, "" for the overall summary
  int frames = 0;                ///< frames scored (N_f)
  int skipped_frames = 0;        ///< frames without any valid ground-truth joint
  int unestimated_frames = 0;    ///< frames the estimator gave no pose for (not scored)
  long joints = 0;               ///< joint errors pooled (sum of N_s)
  double zeta1_m = 0;            ///< Eq. (2.12)/(4.5): mean over frames of the mean joint error
  double zeta1_std_m = 0;        ///< population std of the pooled joint errors (see above)
  double frame_error_std_m = 0;  ///< population std of the per-frame mean joint errors
  std::array<double, kZeta2Steps> zeta2{};          ///< Eq. (4.6) at Zeta2Threshold(i), in [0, 1]
  std::array<double, kJointCount> joint_error_m{};  ///< mean error per joint (NaN: never valid)
  std::array<int, kJointCount> joint_frames{};      ///< frames in which the joint was valid

  double zeta2_at_20cm() const { return zeta2[kZeta2ReportedStep]; }
};

/// Per-sequence summaries (in order of first appearance) and the overall one, in which every
/// scored frame of every sequence counts once.
struct PoseErrorReport {
  std::vector<ErrorSummary> sequences;
  ErrorSummary overall;
  /// What FormatReport calls each joint; empty = kJointNames (a scorer that compared another
  /// point, e.g. ITOP's torso for joint 8, names it here).
  std::array<std::string, kJointCount> joint_labels;
};

/// Scores frames. Fails, naming the sequence, frame and joint, when an estimate of a joint with
/// valid ground truth is not finite.
StatusOr<PoseErrorReport> EvaluatePoses(const std::vector<ScoredFrame>& frames);

/// A human-readable table of a report: zeta_1 (mean, std), zeta_2 at 0.2 m, per-joint errors,
/// per-sequence lines; with `curve`, the whole zeta_2 curve.
std::string FormatReport(const PoseErrorReport& report, bool curve = false);

}  // namespace posecast

#include "posecast/estimators/metrics.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace posecast {
namespace {

// running sums of one summary
struct Accumulator {
  ErrorSummary s;
  double frame_sum = 0, frame_sq = 0;  // per-frame means
  double joint_sum = 0, joint_sq = 0;  // pooled joint errors
  std::array<double, kJointCount> per_joint{};
  std::array<long, kZeta2Steps> within{};

  void Add(const std::array<double, kJointCount>& err, const std::array<bool, kJointCount>& ok,
           int valid) {
    double frame_total = 0, worst = 0;
    for (int j = 0; j < kJointCount; ++j) {
      if (!ok[j]) continue;
      frame_total += err[j];
      joint_sum += err[j];
      joint_sq += err[j] * err[j];
      per_joint[j] += err[j];
      ++s.joint_frames[j];
      worst = std::max(worst, err[j]);
    }
    const double mean = frame_total / valid;
    frame_sum += mean;
    frame_sq += mean * mean;
    s.joints += valid;
    ++s.frames;
    // Eq. (4.6): a true estimate has every joint strictly within d
    for (int i = 0; i < kZeta2Steps; ++i) within[i] += worst < Zeta2Threshold(i) ? 1 : 0;
  }

  ErrorSummary Finish() {
    ErrorSummary out = s;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (out.frames == 0) {
      out.zeta1_m = out.zeta1_std_m = out.frame_error_std_m = nan;
      out.joint_error_m.fill(nan);
      return out;
    }
    out.zeta1_m = frame_sum / out.frames;
    const double jm = joint_sum / out.joints;
    out.zeta1_std_m = std::sqrt(std::max(0.0, joint_sq / out.joints - jm * jm));
    out.frame_error_std_m =
        std::sqrt(std::max(0.0, frame_sq / out.frames - out.zeta1_m * out.zeta1_m));
    for (int i = 0; i < kZeta2Steps; ++i)
      out.zeta2[i] = static_cast<double>(within[i]) / out.frames;
    for (int j = 0; j < kJointCount; ++j)
      out.joint_error_m[j] = out.joint_frames[j] ? per_joint[j] / out.joint_frames[j] : nan;
    return out;
  }
};

}  // namespace

StatusOr<PoseErrorReport> EvaluatePoses(const std::vector<ScoredFrame>& frames) {
  std::vector<Accumulator> seqs;
  std::map<std::string, size_t> index;
  Accumulator all;
  for (const ScoredFrame& f : frames) {
    auto it = index.find(f.sequence);
    if (it == index.end()) {
      it = index.emplace(f.sequence, seqs.size()).first;
      seqs.emplace_back();
      seqs.back().s.sequence = f.sequence;
    }
    Accumulator& acc = seqs[it->second];
    if (!f.estimated) {
      ++acc.s.unestimated_frames;
      ++all.s.unestimated_frames;
      continue;
    }
    std::array<double, kJointCount> err{};
    std::array<bool, kJointCount> ok{};
    int valid = 0;
    for (int j = 0; j < kJointCount; ++j) {
      ok[j] = f.truth_valid[j] && f.truth[j].allFinite();
      if (!ok[j]) continue;
      if (!f.estimate[j].allFinite()) {
        return InvalidArgumentError("sequence '" + f.sequence + "' frame " +
                                    std::to_string(f.frame) + " joint '" +
                                    std::string(kJointNames[j]) + "': the estimate is not finite");
      }
      err[j] = (f.truth[j] - f.estimate[j]).norm();
      ++valid;
    }
    if (valid == 0) {
      ++acc.s.skipped_frames;
      ++all.s.skipped_frames;
      continue;
    }
    acc.Add(err, ok, valid);
    all.Add(err, ok, valid);
  }
  PoseErrorReport report;
  for (Accumulator& a : seqs) report.sequences.push_back(a.Finish());
  report.overall = all.Finish();
  return report;
}

std::string FormatReport(const PoseErrorReport& r, bool curve) {
  std::string out;
  char line[256];
  const ErrorSummary& o = r.overall;
  std::snprintf(line, sizeof line, "frames scored: %d (skipped without ground truth: %d)\n",
                o.frames, o.skipped_frames);
  out += line;
  if (o.unestimated_frames > 0) {
    std::snprintf(line, sizeof line,
                  "frames not estimated: %d (the estimator gave no pose: not in the errors)\n",
                  o.unestimated_frames);
    out += line;
  }
  std::snprintf(line, sizeof line, "zeta_1: %.4f m (std %.4f m over %ld joint errors)\n", o.zeta1_m,
                o.zeta1_std_m, o.joints);
  out += line;
  std::snprintf(line, sizeof line, "zeta_2 at d = 0.20 m: %.4f\n", o.zeta2_at_20cm());
  out += line;
  out += "per-joint mean error (m):\n";
  for (int j = 0; j < kJointCount; ++j) {
    const std::string name =
        r.joint_labels[j].empty() ? std::string(kJointNames[j]) : r.joint_labels[j];
    std::snprintf(line, sizeof line, "  %-15s %.4f  (%d frames)\n", name.c_str(),
                  o.joint_error_m[j], o.joint_frames[j]);
    out += line;
  }
  if (r.sequences.size() > 1) {
    out += "per sequence: zeta_1 (std), zeta_2 at 0.20 m, frames\n";
    for (const ErrorSummary& s : r.sequences) {
      std::snprintf(line, sizeof line, "  %-24s %.4f (%.4f)  %.4f  %d\n", s.sequence.c_str(),
                    s.zeta1_m, s.zeta1_std_m, s.zeta2_at_20cm(), s.frames);
      out += line;
    }
  }
  if (curve) {
    out += "zeta_2 curve: d_m zeta_2\n";
    for (int i = 0; i < kZeta2Steps; ++i) {
      std::snprintf(line, sizeof line, "  %.2f %.4f\n", Zeta2Threshold(i), o.zeta2[i]);
      out += line;
    }
  }
  return out;
}

}  // namespace posecast

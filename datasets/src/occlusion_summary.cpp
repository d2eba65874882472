#include "posecast/datasets/occlusion_summary.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

using ordered_json = nlohmann::ordered_json;
constexpr int kBins = 20;
constexpr double kBinWidth = 0.05;

// six decimals are what a share of frames or pixels needs; fewer digits read better
ordered_json Rounded(double v) {
  if (!std::isfinite(v)) return nullptr;
  return std::round(v * 1e6) / 1e6;
}

ordered_json Share(int64_t count, int64_t of) {
  return of > 0 ? Rounded(static_cast<double>(count) / of) : ordered_json(nullptr);
}

bool HoldsObjects(const ordered_json& j) {
  if (j.is_object()) return true;
  if (j.is_array())
    for (const ordered_json& e : j)
      if (HoldsObjects(e)) return true;
  return false;
}

// JSON with objects indented two spaces a level and lists of numbers on one line (the bins, the
// counts), so the file reads as a table
std::string Pretty(const ordered_json& j, int depth) {
  const std::string in(2 * (depth + 1), ' ');
  std::string out;
  if (j.is_object() && !j.empty()) {
    out = "{\n";
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it != j.begin()) out += ",\n";
      out += in + ordered_json(it.key()).dump() + ": " + Pretty(it.value(), depth + 1);
    }
    return out + "\n" + std::string(2 * depth, ' ') + "}";
  }
  if (j.is_array() && !HoldsObjects(j)) {
    out = "[";
    for (size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + Pretty(j[i], depth + 1);
    return out + "]";
  }
  if (j.is_array() && !j.empty()) {
    out = "[\n";
    for (size_t i = 0; i < j.size(); ++i) out += (i ? ",\n" : "") + in + Pretty(j[i], depth + 1);
    return out + "\n" + std::string(2 * depth, ' ') + "]";
  }
  return j.dump();
}

ordered_json Counts(const std::array<int64_t, kBins>& c) {
  ordered_json a = ordered_json::array();
  for (int64_t n : c) a.push_back(n);
  return a;
}

}  // namespace

FrameOcclusion::FrameOcclusion() {
  joint_occlusion.fill(kJointOcclusionUnknown);
  joint_part_occluded.fill(std::numeric_limits<float>::quiet_NaN());
  part_occluded.fill(std::numeric_limits<float>::quiet_NaN());
}

int OcclusionBin(double fraction) {
  const int bin = static_cast<int>(std::floor(fraction / kBinWidth + 1e-9));
  return std::clamp(bin, 0, kBins - 1);
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double at = std::clamp(q, 0.0, 1.0) * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (at - lo) * (values[hi] - values[lo]);
}

void OcclusionSummary::Add(const FrameOcclusion& f) {
  ++frames_;
  ++measured_[OcclusionBin(f.occluded_fraction)];
  measured_sum_ += f.occluded_fraction;
  if (std::isfinite(f.occlusion_target)) {
    ++target_[OcclusionBin(f.occlusion_target)];
    target_sum_ += f.occlusion_target;
    abs_errors_.push_back(std::fabs(f.occluded_fraction - f.occlusion_target));
  }
  ++kinds_[f.occluder_kind.empty() ? "none" : f.occluder_kind];
  if (!f.has_ground_truth) return;
  ++with_truth_;
  for (int p = 1; p < kBodyPartCount; ++p) {
    if (!std::isfinite(f.part_occluded[p])) continue;
    ++part_frames_[p];
    part_sum_[p] += f.part_occluded[p];
    part_half_[p] += f.part_occluded[p] > 0.5f;
  }
  for (int j = 0; j < kJointCount; ++j) {
    if (f.joint_occlusion[j] >= 4) continue;
    ++joint_frames_[j];
    ++joint_states_[j][f.joint_occlusion[j]];
  }
}

std::string OcclusionSummary::ToJson() const {
  ordered_json bins = ordered_json::array();
  for (int b = 0; b < kBins; ++b)
    bins.push_back({Rounded(b * kBinWidth), Rounded((b + 1) * kBinWidth)});
  ordered_json j;
  j["format"] = "posecast-occlusion-summary";
  j["version"] = 1;
  j["frames"] = frames_;
  j["frames_with_ground_truth"] = with_truth_;
  j["occluded_fraction"] = {{"bin_width", kBinWidth},
                            {"bins", bins},
                            {"counts", Counts(measured_)},
                            {"mean", frames_ ? Rounded(measured_sum_ / frames_) : nullptr}};
  const int64_t targets = static_cast<int64_t>(abs_errors_.size());
  if (targets == 0) {
    j["target"] = nullptr;
  } else {
    auto within = [&](double tol) {
      int64_t n = 0;
      // the tolerance is met at equality; 1e-12 absorbs the rounding of measured - target
      for (double e : abs_errors_) n += e <= tol + 1e-12;
      return Share(n, targets);
    };
    j["target"] = {{"frames", targets},
                   {"counts", Counts(target_)},
                   {"mean", Rounded(target_sum_ / targets)},
                   {"abs_error",
                    {{"within_0_01", within(0.01)},
                     {"within_0_02", within(0.02)},
                     {"within_0_05", within(0.05)},
                     {"median", Rounded(Percentile(abs_errors_, 0.5))},
                     {"p90", Rounded(Percentile(abs_errors_, 0.9))},
                     {"max", Rounded(*std::max_element(abs_errors_.begin(), abs_errors_.end()))}}}};
  }
  ordered_json parts = ordered_json::object();
  for (int p = 1; p < kBodyPartCount; ++p) {
    const int64_t n = part_frames_[p];
    parts[std::string(kBodyPartNames[p])] = {
        {"frames", n},
        {"mean_occluded", n ? Rounded(part_sum_[p] / n) : nullptr},
        {"more_than_half_hidden", Share(part_half_[p], n)}};
  }
  j["parts"] = parts;
  ordered_json joints = ordered_json::object();
  for (int k = 0; k < kJointCount; ++k) {
    ordered_json row = {{"frames", joint_frames_[k]}};
    for (int s = 0; s < 4; ++s)
      row[JointOcclusionName(static_cast<JointOcclusion>(s))] =
          Share(joint_states_[k][s], joint_frames_[k]);
    joints[std::string(kJointNames[k])] = row;
  }
  j["joints"] = joints;
  ordered_json kinds = ordered_json::object();
  for (const auto& [kind, n] : kinds_) kinds[kind] = n;  // std::map: sorted
  j["occluder_kinds"] = kinds;
  return Pretty(j, 0) + "\n";
}

}  // namespace posecast

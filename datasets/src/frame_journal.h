// What a sequence writer keeps of each frame once its images are on disk: the journal record
// (frames.jsonl, one JSON line per frame) and the rows and lists Finish() builds from the
// records (joints.csv, meta.json's per-frame lists). Private to datasets.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "posecast/core/camera.h"
#include "posecast/core/joints.h"
#include "posecast/datasets/occlusion_summary.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// One frame's record.
struct FrameMeta {
  int frame = 0;
  double time_s = 0;
  CameraPose pose;
  std::array<Eigen::Vector3d, kJointCount> joints_world;
  std::array<bool, kJointCount> visible{};
  FrameOcclusion occlusion;  ///< occluded_fraction always; the rest when has_ground_truth
};

/// The integer `v` (the value of `key` in a record) as a T. nlohmann's get<int>() is undefined
/// behaviour for a number like 1e300 (a float cast out of range) and wraps -1 into a size_t
/// silently; this throws std::invalid_argument naming the key unless `v` is a JSON integer that
/// T holds.
template <typename T>
T JsonInteger(const nlohmann::json& v, const char* key) {
  static_assert(std::is_integral_v<T> && sizeof(T) <= 8, "an integer type of at most 64 bits");
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u <= static_cast<uint64_t>(std::numeric_limits<T>::max())) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const int64_t s = v.get<int64_t>();
    const bool fits = std::is_signed_v<T>
                          ? s >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
                                s <= static_cast<int64_t>(std::numeric_limits<T>::max())
                          : s >= 0 && static_cast<uint64_t>(s) <=
                                          static_cast<uint64_t>(std::numeric_limits<T>::max());
    if (fits) return static_cast<T>(s);
  }
  throw std::invalid_argument(std::string("'") + key + "' must be an integer in [" +
                              std::to_string(std::numeric_limits<T>::min()) + ", " +
                              std::to_string(std::numeric_limits<T>::max()) + "], got " + v.dump());
}

/// A rotation as three rows of three numbers, and a vector as three numbers.
nlohmann::json RowMajor(const Eigen::Matrix3d& r);
nlohmann::json Vec3(const Eigen::Vector3d& v);

/// The journal line of a record (without its newline).
nlohmann::json MetaToJson(const FrameMeta& m);
/// A journal line back; records of an older posecast lack the occlusion ground truth (then
/// has_ground_truth is false). Throws nlohmann's exceptions on a malformed record, and
/// std::invalid_argument on a value out of range, naming the key.
FrameMeta MetaFromJson(const nlohmann::json& j);

/// joints.csv of the records: the header and one row per frame and joint.
std::string JointsCsvText(const CameraIntrinsics& intrinsics, const std::vector<FrameMeta>& frames);

/// Adds meta.json's per-frame lists to `meta`: time_s, occluded_fraction, occlusion_target,
/// occluder_kind, part_occluded.
void AddFrameLists(const std::vector<FrameMeta>& frames, nlohmann::json* meta);

/// meta.json's "occlusion": the scenario's occlusion block as written, or null.
nlohmann::json OcclusionBlockJson(const std::optional<ScenarioOcclusion>& occlusion);

}  // namespace posecast

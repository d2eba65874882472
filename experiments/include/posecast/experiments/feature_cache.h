// The feature cache of the experiments: features extracted once per scenario, seed, frame
// selection and extractor, kept on disk so that reruns and other protocols skip rendering.
//
// DIR/cache/<NAME>-<16 hex>.feat, one file per feature; the hex digits are the FNV-1a 64 hash
// (core/hash.h) of the key. Layout (posecast/core/byte_io.h encoding, little-endian):
//   0   12  magic "POSECASTFEA\0"   12  u32 version (kFeatureCacheVersion)
//   16  8   u64 payload bytes       24  u32 CRC-32 of the payload (core/hash.h)  28 u32 0
//   32  payload: str key, u64 N, u32 D, N x D f32 features, N x 45 f64 poses (camera metres),
//       N x (str sequence, i32 frame, str action, str body, str clip, f64 occluded fraction,
//       f64 occlusion target (NaN = none), 15 x u8 joint occlusion)   (str = u32 length + bytes)
// Version 2 added the occlusion fields of each frame record; a version-1 file is recomputed.
// A file whose size, magic, version, checksum, key or lengths do not match is not used.
#pragma once

#include <cstdint>
#include <string>

#include "posecast/core/status.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/pose.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

inline constexpr uint32_t kFeatureCacheVersion = 2;

/// Which frames of each sequence an experiment uses: 0, every, 2 every, ... (at most
/// max_per_sequence of them when > 0).
struct FrameSelection {
  int every = 1;
  int max_per_sequence = 0;
  /// "every=4;max=0", for cache keys and messages.
  std::string ToString() const;
};

/// The cache key of a feature (its canonical spec) over a scenario's frames.
std::string FeatureCacheKey(const Scenario& scenario, uint64_t seed,
                            const FrameSelection& selection, const std::string& feature_spec);
/// The cache file of a key in `cache_dir`: "<cache_dir>/<NAME>-<hash of key>.feat".
std::string FeatureCachePath(const std::string& cache_dir, const FeatureSpec& feature,
                             const std::string& key);
/// Writes a cache file atomically (layout in the file comment).
Status WriteFeatureCache(const std::string& path, const std::string& key, const TrainingSet& set);
/// Reads a cache file; fails (naming the file and what was wrong) unless it is intact and holds
/// `key`.
StatusOr<TrainingSet> ReadFeatureCache(const std::string& path, const std::string& key);

}  // namespace posecast

#include "posecast/experiments/feature_cache.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "posecast/core/atomic_file.h"
#include "posecast/core/byte_io.h"
#include "posecast/core/hash.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

constexpr char kCacheMagic[12] = {'P', 'O', 'S', 'E', 'C', 'A', 'S', 'T', 'F', 'E', 'A', '\0'};
constexpr size_t kCacheHeaderBytes = 32;

}  // namespace

std::string FrameSelection::ToString() const {
  return "every=" + std::to_string(every) + ";max=" + std::to_string(max_per_sequence);
}

std::string FeatureCacheKey(const Scenario& scenario, uint64_t seed,
                            const FrameSelection& selection, const std::string& feature_spec) {
  return "scenario=" + scenario.text_hash + "|seed=" + std::to_string(seed) +
         "|frames=" + selection.ToString() + "|poses=camera|feature=" + feature_spec;
}

std::string FeatureCachePath(const std::string& cache_dir, const FeatureSpec& feature,
                             const std::string& key) {
  return (fs::path(cache_dir) / (std::string(feature.name()) + "-" + Fnv1a64Hex(key) + ".feat"))
      .string();
}

Status WriteFeatureCache(const std::string& path, const std::string& key, const TrainingSet& set) {
  if (static_cast<size_t>(set.features.rows()) != set.poses.size() ||
      set.meta.size() != set.poses.size())
    return InvalidArgumentError(path + ": features, poses and meta differ in count");
  ByteWriter p;
  p.Str(key);
  p.U64(set.poses.size());
  p.U32(static_cast<uint32_t>(set.features.cols()));
  p.F32Array(set.features.data(), static_cast<size_t>(set.features.size()));  // row by row
  for (const Pose15& pose : set.poses)
    for (const Eigen::Vector3d& j : pose)
      for (int c = 0; c < 3; ++c) p.F64(j[c]);
  for (const FrameMetadata& m : set.meta) {
    p.Str(m.sequence);
    p.I32(m.frame);
    p.Str(m.action);
    p.Str(m.body);
    p.Str(m.clip);
    p.F64(m.occluded_fraction);
    p.F64(m.occlusion_target);
    for (uint8_t j : m.joint_occlusion) p.U8(j);
  }
  ByteWriter h;
  h.Raw(std::string_view(kCacheMagic, sizeof kCacheMagic));
  h.U32(kFeatureCacheVersion);
  h.U64(p.bytes().size());
  h.U32(Crc32(p.bytes().data(), p.bytes().size()));
  h.U32(0);
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  return AtomicFile::WriteAll(path, h.bytes() + p.bytes());
}

StatusOr<TrainingSet> ReadFeatureCache(const std::string& path, const std::string& key) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFoundError(path + ": no cache file");
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.size() < kCacheHeaderBytes)
    return InvalidArgumentError(path + ": " + std::to_string(bytes.size()) +
                                " bytes, shorter than the 32-byte header");
  if (std::memcmp(bytes.data(), kCacheMagic, sizeof kCacheMagic) != 0)
    return InvalidArgumentError(path + ": not a posecast feature cache (bad magic)");
  ByteReader h(bytes, sizeof kCacheMagic, path);
  const uint32_t version = h.U32("the header");
  const uint64_t payload = h.U64("the header");
  const uint32_t crc = h.U32("the header");
  if (version != kFeatureCacheVersion)
    return InvalidArgumentError(path + ": cache version " + std::to_string(version) +
                                ", expected " + std::to_string(kFeatureCacheVersion));
  if (payload != bytes.size() - kCacheHeaderBytes)
    return InvalidArgumentError(path + ": payload size " + std::to_string(payload) +
                                " does not match the file (" +
                                std::to_string(bytes.size() - kCacheHeaderBytes) + " bytes)");
  if (Crc32(bytes.data() + kCacheHeaderBytes, payload) != crc)
    return InvalidArgumentError(path + ": checksum mismatch (the file is damaged)");
  ByteReader r(bytes, kCacheHeaderBytes, path);
  const std::string stored_key = r.Str("the key");
  if (!r.ok()) return InvalidArgumentError(path + ": truncated key");
  if (stored_key != key)
    return InvalidArgumentError(path + ": holds '" + stored_key + "', expected '" + key + "'");
  const uint64_t n = r.U64("the frame count");
  const uint32_t d = r.U32("the dimension");
  if (!r.ok() || d == 0 || n > r.remaining() / (sizeof(float) * d + 45 * sizeof(double)))
    return InvalidArgumentError(path + ": frame count or dimension does not fit the file");
  TrainingSet set;
  set.features.resize(static_cast<Eigen::Index>(n), d);
  r.F32Array(set.features.data(), n * d, "the features");
  set.poses.resize(n);
  for (Pose15& pose : set.poses)
    for (Eigen::Vector3d& j : pose)
      for (int c = 0; c < 3; ++c) j[c] = r.F64("the poses");
  set.meta.resize(n);
  for (FrameMetadata& m : set.meta) {
    m.sequence = r.Str("a frame record");
    m.frame = r.I32("a frame record");
    m.action = r.Str("a frame record");
    m.body = r.Str("a frame record");
    m.clip = r.Str("a frame record");
    m.occluded_fraction = r.F64("a frame record");
    m.occlusion_target = r.F64("a frame record");
    for (uint8_t& j : m.joint_occlusion) j = r.U8("a frame record");
  }
  if (!r.ok() || !r.at_end())
    return InvalidArgumentError(path + ": frame records do not match the file's length");
  if (!set.features.allFinite()) return InvalidArgumentError(path + ": non-finite feature");
  return set;
}

}  // namespace posecast

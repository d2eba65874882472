// The manifest of a shard's part folder (shard.json, shards.h): which run and which frames the
// part holds, with which outputs. Written by the generator when the part is complete, read by
// the merge. Private to datasets.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/datasets/shards.h"

namespace posecast {

struct ShardManifest {
  Shard shard;
  std::string scenario_name;
  std::string scenario_hash;  ///< with the seed, as SequenceInfo::scenario_hash
  uint64_t seed = 0;
  std::string posecast_version;
  /// every sequence of the run and its frames in the run (the partition's input)
  std::vector<std::pair<std::string, int>> sequences;
  std::vector<ShardRange> ranges;  ///< this shard's
  /// the files of each sequence folder (first_frame, force, png and fsync are not recorded)
  SequenceWriterOptions outputs;
  bool itop_h5 = false;
  bool occlusion_summary = false;
  struct ItopFile {
    std::string name;  ///< the stem: <name>_depth_map.h5, <name>_labels.h5
    int width = 0, height = 0;
    int64_t frames = 0;
  };
  std::vector<ItopFile> itop;

  std::string ToJson() const;
  /// Reads PART/shard.json, naming the file and the key that is wrong.
  static StatusOr<ShardManifest> Read(const std::string& part);
};

}  // namespace posecast

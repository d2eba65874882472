// Sharded feature extraction, the expensive part of `posecast evaluate`, and its merge.
//
// `posecast evaluate SCENARIO --experiment E --shard I/N --out PART` runs every extraction of
// E's plan (ExperimentInfo::plan: the scenario, or a variant of it, with the features E needs)
// on shard I's slice of the selected frames (the partition of shards.h over the frames in
// sequence then frame order) and writes them to PART/cache/ as part cache files (the feature
// cache's layout, keyed by the single run's key and the shard), then PART/shard.json, which
// says the part is complete. `posecast merge PART... --out DIR` joins the N parts' rows into
// DIR/cache/, each file byte for byte the cache file a single `posecast evaluate` writes; a
// `posecast evaluate ... --out DIR` then reads every feature from the cache and only trains
// and tests. Missing, duplicate and foreign parts are errors naming them; a shard is rerun alone
// (its part cache files are reused).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/shards.h"
#include "posecast/experiments/experiment.h"

namespace posecast {

/// The format of a feature part's shard.json.
inline constexpr const char* kFeatureShardFormat = "posecast-feature-shard";

/// What one shard extracted.
struct FeatureShardReport {
  int jobs = 0;                    ///< extractions of the plan
  int64_t frames = 0;              ///< this shard's frames over every extraction
  int64_t frames_total = 0;        ///< the single run's
  int64_t frames_rendered = 0;     ///< 0 when every part file was there already
  std::vector<std::string> files;  ///< the part cache files
};

/// Shard `shard` of every extraction of options.experiment's plan on `simulation`, into
/// options.out_dir (the part folder): part cache files in its cache/ and shard.json last.
StatusOr<FeatureShardReport> ExtractExperimentShard(Simulation& simulation,
                                                    const ExperimentOptions& options, Shard shard);

struct FeatureMergeReport {
  int shards = 0;
  int files = 0;       ///< cache files written
  int64_t frames = 0;  ///< rows over every file
  double seconds = 0;
};

/// Joins the parts of every shard of one sharded extraction into out_dir/cache/ (out_dir must
/// not exist or be empty; it is built beside itself and renamed when complete).
StatusOr<FeatureMergeReport> MergeFeatureShards(const std::vector<std::string>& parts,
                                                const std::string& out_dir);

/// The "format" of PART/shard.json: "posecast-shard" (generate), kFeatureShardFormat, or an
/// error naming the file when it is missing or unreadable.
StatusOr<std::string> ShardPartFormat(const std::string& part);

}  // namespace posecast

// Sharded generation: a run's frames cut into N contiguous parts that N processes write on their
// own (a Slurm job array, a Kubernetes Indexed Job, a shell loop), and the merge that joins the
// parts into the folder one process would have written, byte for byte.
//
// The partition: the run's frames in their order (sequence after sequence, each capped by
// --frames) are numbered 0..T-1, and shard I of N takes frames [floor(I T / N),
// floor((I + 1) T / N)), so every shard holds floor(T / N) or ceil(T / N) frames. A shard's
// frames are one or more (sequence, first, end) ranges; a sequence may be split between shards.
// Rendering a frame depends only on the scenario, the seed, the sequence and the frame index
// (its noise streams are per frame), so a shard renders exactly the frames a single run would.
//
// A shard's part folder (posecast generate --shard I/N --out PART) holds, for each of its
// ranges, PART/<sequence>/ as a single run writes it but with the range's frames only (their
// files keep the run's frame numbers; progress.json records the first frame), PART/itop/ with
// the pair of its frames, and, written last, PART/shard.json: the manifest that says the part is
// complete (kShardManifestFile). A part is resumed like any dataset, so an interrupted or failed
// shard is rerun alone with the same command.
//
// The merge (posecast merge PART... --out DIR) checks that the parts are the N shards of one
// run, each once, then writes DIR: every sequence assembled from its parts
// (SequenceWriter::Assemble: frame files hard-linked or copied, records rebuilt), one ITOP pair
// per resolution with the shards' rows in run order, and occlusion_summary.json when the run
// writes the occlusion outputs. DIR is built beside itself (DIR.merging) and renamed into place
// when complete, so it never holds half a dataset.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {

/// Shard `index` of `count`.
struct Shard {
  int index = 0;
  int count = 1;
};

/// The most shards a run may be cut into.
inline constexpr int kMaxShards = 100000;

/// Parses "I/N" (0 <= I < N <= kMaxShards), naming what is wrong.
StatusOr<Shard> ParseShard(std::string_view text);

/// "I/N", as --shard takes it.
std::string ShardText(int index, int count);

/// Ok when `given` holds every shard index 0..count-1; else an error that counts the missing
/// shards and names the first ten, then says `remedy` (e.g. "run posecast generate with
/// --shard I/N for each, then merge again").
Status CheckEveryShard(const std::set<int>& given, int count, const std::string& remedy);

/// Frames [first, end) of sequence `sequence` (its index in the run).
struct ShardRange {
  int sequence = 0;
  int first = 0;
  int end = 0;
  int frames() const { return end - first; }
  bool operator==(const ShardRange& o) const {
    return sequence == o.sequence && first == o.first && end == o.end;
  }
};

/// The ranges of `shard` for a run whose sequences have `frames[s]` frames each, in run order.
/// Empty when the shard has no frames (N > T).
std::vector<ShardRange> ShardRanges(const std::vector<int>& frames, Shard shard);

/// How even the partition is: the largest shard's frames over the mean (1 = perfect).
double ShardBalance(const std::vector<int>& frames, int count);

/// The manifest of a complete part, in the part folder.
inline constexpr const char* kShardManifestFile = "shard.json";

struct MergeOptions {
  /// Sync what the merge writes before DIR is renamed into place, and DIR's parent after.
  bool fsync = true;
};

struct MergeReport {
  int shards = 0;
  int sequences = 0;
  int64_t frames = 0;
  int itop_pairs = 0;
  /// DIR/occlusion_summary.json when the run writes the occlusion outputs, else empty.
  std::string occlusion_summary;
  double seconds = 0;
};

/// The working folder of a merge into `out`: built as "<out>.merging" and renamed over `out`
/// (which must not exist or be empty) by Commit(); removed when destroyed uncommitted. A
/// working folder left by an interrupted merge (it holds a marker file) is removed by the next
/// Create(); any other folder of that name is an error.
class MergeFolder {
 public:
  explicit MergeFolder(const std::string& out);
  ~MergeFolder();
  MergeFolder(const MergeFolder&) = delete;
  MergeFolder& operator=(const MergeFolder&) = delete;
  /// Checks `out` and creates the working folder.
  Status Create();
  const std::string& path() const { return path_; }
  /// Renames the working folder to `out`; with `sync`, its file system is synced first and
  /// the parent folder after.
  Status Commit(bool sync);

 private:
  void Remove();
  std::string out_, path_;
  bool created_ = false, done_ = false;
};

/// Joins `parts` (the part folders of every shard of one run, in any order) into `out_dir`,
/// which must not exist or be empty. A part that is not complete, belongs to another run, or
/// is given twice, and a shard that is missing, is an error naming it (and, for a missing
/// shard, the --shard to rerun); nothing is left in `out_dir` then.
StatusOr<MergeReport> MergeShards(const std::vector<std::string>& parts, const std::string& out_dir,
                                  const MergeOptions& options = {});

}  // namespace posecast

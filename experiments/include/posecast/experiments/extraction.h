// Features of many frames: rendered by a Simulation or read from a generated Dataset, each
// frame passed to every extractor, in parallel over frames.
//
// Each frame gives one feature row per extractor and one pose. Poses are stored in the CAMERA
// frame of the frame's sensor (x right, y down, z forward, metres): the features describe the
// body as the sensor sees it, so a model learns camera-frame joints (pose_model.h). Errors are
// rigid-motion invariant, so zeta_1 in the camera frame equals zeta_1 in the world frame.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "posecast/core/depth_image.h"
#include "posecast/core/status.h"
#include "posecast/datasets/dataset.h"
#include "posecast/datasets/shards.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/pose.h"
#include "posecast/experiments/feature_cache.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

/// Options of feature extraction over many frames.
struct ExtractionOptions {
  FrameSelection selection;
  int threads = 0;        ///< extraction threads over frames, 0 = DefaultThreadCount()
  std::string cache_dir;  ///< "" = no cache
  /// Called with (frames done, frames in all) while frames are rendered and extracted.
  std::function<void(int64_t, int64_t)> progress;
  /// Extract only this shard's frames (shards.h: a contiguous, frame-balanced slice of the
  /// selected frames in sequence then frame order) into part cache files in cache_dir, for
  /// MergeFeatureShards() (feature_shards.h). The result holds the slice's rows.
  std::optional<Shard> shard;
};

/// One feature's slice written by a sharded extraction: what the merge needs to rebuild the
/// single run's cache file.
struct FeatureShardFile {
  std::string file;            ///< the single run's cache file name (in cache_dir)
  std::string key;             ///< its key
  std::string part_file;       ///< this shard's cache file name
  std::string part_key;        ///< its key: the key and the shard
  int64_t frames = 0;          ///< the single run's frames
  int64_t first = 0, end = 0;  ///< the slice [first, end) of them in this shard
};

/// What ExtractScenarioFeatures did.
struct ExtractionReport {
  std::vector<bool> from_cache;  ///< per feature spec: read from a valid cache file
  std::vector<std::string> cache_files;
  int64_t frames = 0;              ///< frames per feature
  int64_t frames_rendered = 0;     ///< 0 when every feature came from the cache
  std::vector<std::string> notes;  ///< e.g. "cache file X is corrupt (...): recomputed"
  /// With ExtractionOptions::shard: the part cache file of each feature.
  std::vector<FeatureShardFile> shard_files;
};

/// The indices 0, every, 2 every, ... of `frame_count` frames that `selection` keeps.
std::vector<int> SelectedFrames(int frame_count, const FrameSelection& selection);

/// The selected frames of every sequence, each rendered once and passed to every extractor of
/// `features`, extraction parallel over frames with one extractor per thread. Result i belongs
/// to features[i]; rows are in sequence order, then frame order; poses in the camera frame;
/// meta filled (body = the scenario's body name, clip = the clip file's stem, the frame's
/// measured occluded fraction, its occlusion target and per-joint occlusion). With a cache
/// folder, valid cache files are read instead and new results written. A frame whose
/// extraction fails fails the run, naming the sequence, frame and feature.
StatusOr<std::vector<TrainingSet>> ExtractScenarioFeatures(Simulation& simulation,
                                                           const std::vector<FeatureSpec>& features,
                                                           const ExtractionOptions& options,
                                                           ExtractionReport* report = nullptr);

/// The features of a generated dataset's selected frames (the selection applies per
/// sequence); meta: sequence = clip = the sequence name, body = its text before the first '_',
/// action from meta.json.
StatusOr<TrainingSet> ExtractDatasetFeatures(const Dataset& dataset, const FeatureSpec& feature,
                                             const ExtractionOptions& options);

}  // namespace posecast

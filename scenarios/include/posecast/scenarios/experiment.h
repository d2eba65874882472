// The chapter-2 experiment of the dissertation (Sec. 2.3, Tables 2.2 / 2.3, Figs. 2.11-2.13) on
// posecast's synthetic frames, and the pieces `posecast train`, `estimate` and `evaluate` share.
//
// Frames come from a Simulation (every `every`-th frame of each sequence) or from a generated
// dataset folder. Each frame gives one feature row per extractor and one pose. Poses are stored
// in the CAMERA frame of the frame's sensor (x right, y down, z forward, metres): the features
// describe the body as the sensor sees it and do not know where in the world the person walks,
// so a model learns camera-frame joints and `estimate` maps them to the world with the frame's
// camera pose (X = R^T X_c + C, Eq. (2.9)). Errors are rigid-motion invariant, so zeta_1 in the
// camera frame equals zeta_1 in the world frame.
//
// Feature cache: DIR/cache/<NAME>-<16 hex>.feat, one file per feature, keyed by the scenario's
// text hash, the seed, the frame selection and the extractor's spec(). Layout (little-endian):
//   0   12  magic "POSECASTFEA\0"   12  u32 version (kFeatureCacheVersion)
//   16  8   u64 payload bytes       24  u32 CRC-32 of the payload (model_file.h Crc32)  28 u32 0
//   32  payload: str key, u64 N, u32 D, N x D f32 features, N x 45 f64 poses (camera metres),
//       N x (str sequence, i32 frame, str action, str body, str clip)      (str = u32 length + bytes)
// A file whose size, magic, version, checksum, key or lengths do not match is recomputed.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/metrics.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

inline constexpr uint32_t kFeatureCacheVersion = 1;

/// Which frames of each sequence an experiment uses: 0, every, 2 every, ... (at most
/// max_per_sequence of them when > 0).
struct FrameSelection {
  int every = 1;
  int max_per_sequence = 0;
  /// "every=4;max=0", for cache keys and messages.
  std::string ToString() const;
};

/// Options of feature extraction over many frames.
struct ExtractionOptions {
  FrameSelection selection;
  int threads = 0;        ///< extraction threads over frames, 0 = DefaultThreadCount()
  std::string cache_dir;  ///< "" = no cache
  /// Called with (frames done, frames in all) while frames are rendered and extracted.
  std::function<void(int64_t, int64_t)> progress;
};

/// What ExtractScenarioFeatures did.
struct ExtractionReport {
  std::vector<bool> from_cache;  ///< per feature spec: read from a valid cache file
  std::vector<std::string> cache_files;
  int64_t frames = 0;            ///< frames per feature
  int64_t frames_rendered = 0;   ///< 0 when every feature came from the cache
  std::vector<std::string> notes;  ///< e.g. "cache file X is corrupt (...): recomputed"
};

/// The DepthInput of a simulated frame (its noisy depth, labels and camera).
DepthInput ToDepthInput(const SimulatedFrame& frame);

/// The selected frames of every sequence, each rendered once and passed to every extractor of
/// `feature_specs` (MakeFeatureExtractor specs), extraction parallel over frames with one
/// extractor per thread. Result i belongs to feature_specs[i]; rows are in sequence order, then
/// frame order; poses in the camera frame (file comment); meta filled (body = the scenario's
/// body name, clip = the clip file's stem). With a cache folder, valid cache files are read
/// instead and new results written. A frame whose extraction fails fails the run, naming the
/// sequence, frame and feature.
StatusOr<std::vector<TrainingSet>> ExtractScenarioFeatures(
    Simulation& simulation, const std::vector<std::string>& feature_specs,
    const ExtractionOptions& options, ExtractionReport* report = nullptr);

/// The cache key of a feature over a scenario's frames.
std::string FeatureCacheKey(const Scenario& scenario, uint64_t seed, const FrameSelection& selection,
                            const std::string& feature_spec);
/// Writes a cache file atomically (layout in the file comment).
Status WriteFeatureCache(const std::string& path, const std::string& key, const TrainingSet& set);
/// Reads a cache file; fails (naming the file and what was wrong) unless it is intact and holds
/// `key`.
StatusOr<TrainingSet> ReadFeatureCache(const std::string& path, const std::string& key);

/// A generated sequence's camera.json (dataset_writer.cpp): the intrinsics and the pose of
/// frame `frame`. Errors name the file and the key.
StatusOr<Camera> LoadSequenceCamera(const std::string& camera_json, int frame);
/// A 16-bit depth PNG (millimetres, 0 = none) with its camera as a DepthInput (metres).
StatusOr<DepthInput> LoadDepthInput(const std::string& depth_png, const Camera& camera);
/// The features of a generated dataset: `dir` is a sequence folder (depth/, camera.json,
/// joints.csv, meta.json) or a folder of them; the selection applies per sequence.
StatusOr<TrainingSet> ExtractDatasetFeatures(const std::string& dir, const std::string& feature_spec,
                                             const ExtractionOptions& options);

/// A model choice "FEATURE:MODEL", FEATURE in VISH, VFH, AGEX (or a full feature spec
/// "VISH:key=value;..." followed by ":knn"), MODEL in knn, svm.
struct ModelSpec {
  std::string feature_spec;  ///< e.g. "VISH"
  ModelKind kind = ModelKind::kKnn;
  int k = 3;                 ///< k-NN's k
};
/// Parses "VISH:knn", "vfh:svm", ...; the message names the part that is wrong.
StatusOr<ModelSpec> ParseModelSpec(const std::string& text, int k = 3);

/// Trains one model on a training set of the given feature (its canonical spec()).
StatusOr<PoseModel> TrainPoseModel(const TrainingSet& set, const ModelSpec& spec,
                                   const std::string& canonical_feature_spec,
                                   const SvmOptions& svm = {});
/// The extractor a model was trained with.
StatusOr<std::unique_ptr<FeatureExtractor>> ModelFeatureExtractor(const PoseModel& model);
/// The model's camera-frame estimate for one frame, mapped to the world with the frame's camera.
StatusOr<Pose15> EstimateWorldPose(const PoseModel& model, const FeatureExtractor& extractor,
                                   const DepthInput& input);
/// {"joints": [{"name": "head", "world_m": [x, y, z]}, ...]} in ITOP order (core/joints.h).
std::string PoseJson(const Pose15& world);

/// What `posecast evaluate` runs.
struct ExperimentOptions {
  std::string out_dir;
  FrameSelection selection;
  std::vector<std::string> features = {"VISH", "VFH", "AGEX"};
  int k = 3;                            ///< the tables' k (dissertation: 3)
  std::vector<int> k_sweep = {1, 2, 4, 8, 16};  ///< Fig. 2.12
  bool svm = true;                      ///< also train SVMs (Table 2.3)
  bool cross_validation = true;         ///< also run 5-fold CV
  uint64_t split_seed = 2016;
  int threads = 0;
  std::function<void(int64_t, int64_t)> progress;
  std::function<void(const std::string&)> log;  ///< one line of progress text
};

/// One feature x model under one protocol.
struct ExperimentRow {
  std::string feature;  ///< "VISH"
  std::string model;    ///< "knn" or "svm"
  int k = 0;            ///< k-NN's k, 0 for SVM
  PoseErrorReport report;
};

/// One protocol's rows.
struct ProtocolResult {
  std::string name;         ///< "random-80-20", "cv5", "cross-body", "held-out-clips"
  std::string description;  ///< how it splits
  int train_frames = 0, test_frames = 0;
  std::vector<ExperimentRow> rows;  ///< k-NN at options.k, the k sweep, SVM
};

struct ExperimentResult {
  int frames = 0;
  std::vector<ProtocolResult> protocols;
  ExtractionReport extraction;
  std::vector<std::string> files;  ///< results.json and the PNGs written
};

/// Renders (or reuses from out_dir/cache) the features, trains and tests every feature x model
/// pair under every protocol (protocols.h), writes out_dir/results.json and the PNG figures.
StatusOr<ExperimentResult> RunExperiment(Simulation& simulation, const ExperimentOptions& options);

/// Tables in the form of Table 2.2 (k-NN at k) and Table 2.3 (SVM) for a protocol: one line per
/// test sequence and an overall line, "error (std)" in metres per feature; then the k sweep.
std::string FormatProtocolTables(const ProtocolResult& protocol, int k);

/// results.json's text.
std::string ExperimentJson(const ExperimentResult& result, const ExperimentOptions& options);

}  // namespace posecast

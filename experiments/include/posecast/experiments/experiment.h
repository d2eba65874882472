// Experiments over a scenario's frames: each one is a file in experiments/src/ (chapter2.cpp:
// Sec. 2.3, Tables 2.2 / 2.3, Figs. 2.11-2.13) and one line in registry.cpp, and `posecast
// evaluate --experiment NAME` runs it. An experiment extracts features (extraction.h, cached
// in out_dir/cache), trains and tests models under protocols (protocol_runner.h), and writes
// out_dir/results.json and PNG figures (results.h).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/knn_index.h"
#include "posecast/estimators/metrics.h"
#include "posecast/experiments/extraction.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

/// What `posecast evaluate` runs.
struct ExperimentOptions {
  std::string experiment = "chapter2";  ///< a registered name (Experiments())
  std::string out_dir;
  FrameSelection selection;
  std::vector<FeatureSpec> features = {
      {FeatureKind::kVish, ""}, {FeatureKind::kVfh, ""}, {FeatureKind::kAgex, ""}};
  /// The name of each feature in tables, results.json and figures; empty = the feature's
  /// name ("VISH"). Two specs of one feature (e.g. the k-d tree and the organised-image
  /// pre-processing) need labels of their own.
  std::vector<std::string> feature_labels;
  /// The label of feature i.
  std::string FeatureLabel(size_t i) const;
  /// The extraction every experiment runs: the selection, threads and progress, cached in
  /// out_dir/cache.
  ExtractionOptions Extraction() const;
  int k = 3;                                    ///< the tables' k (dissertation: 3)
  std::vector<int> k_sweep = {1, 2, 4, 8, 16};  ///< Fig. 2.12
  /// k-NN search indexes tested beside the exact search at k (rows with `search` set): their
  /// zeta_1 and recall@k against the exact neighbours. Empty = the exact search only. An index
  /// whose PCA is not narrower than the feature, or wider than a training set, and IVF-PQ on
  /// fewer than 256 training rows, are skipped there.
  std::vector<KnnIndexSpec> knn_indexes;
  bool svm = true;               ///< also train SVMs (Table 2.3)
  bool cross_validation = true;  ///< also run 5-fold CV
  uint64_t split_seed = 2016;
  int trials = 10;  ///< chapter3: trials of 5-fold CV under the dissertation's protocol
  /// chapter3: the weighted VISH's alpha (ModelSpec::vish_alpha), 0 = plain concatenation
  double vish_alpha = 0.5;
  /// chapter3: the AMM's CART split search, CartOptions::features_per_split (-1 = sqrt(D),
  /// posecast's default; 0 = every dimension, the dissertation's bagging)
  int amm_features_per_split = -1;
  double amm_z = 0.1;  ///< chapter3: Eq. (3.10)'s z (the dissertation's 0.1)
  /// chapter3: the actions, "label" (data/mocap/actions.yaml's labels) or "clip" (every clip
  /// its own action, as the dissertation's 28 sequences were its 28 actions)
  std::string chapter3_actions = "label";
  /// chapter4: NND-AMM's clustering-inconsistency threshold (NnAmmOptions::threshold's 0.5;
  /// the dissertation's 0.6 selects the root on posecast's key poses)
  double chapter4_threshold = 0.5;
  /// chapter4: the networks' input layer, principal components of VISH (0 = every column)
  int nn_components = 256;
  /// chapter4: NND-AMM at every threshold 0 .. 1.1 on trial 1 (Fig. 4.20-4.23)
  bool chapter4_sweep = true;
  /// chapter4: Table 4.4 also on the frames rendered with random box occluders hiding these
  /// target fractions of the body (empty = the cuboid occlusion only)
  std::vector<double> chapter4_real_fractions = {0.3};
  /// occlusion: the whole-body test sets' target occluded fractions, each in [0, 0.95]
  std::vector<double> occlusion_levels = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  /// occlusion: one test set per name (a part group of OcclusionPartGroups() or a Fig. 3.10
  /// part) with the occluders aimed at it, at occlusion_part_level
  std::vector<std::string> occlusion_parts = {"legs", "upper_body", "left_arm", "right_arm"};
  double occlusion_part_level = 0.3;
  /// occlusion: the models, of knn (at k), svm (only with `svm`), amm, nn-amm and nnd-amm
  std::vector<std::string> occlusion_models = {"knn", "svm", "amm", "nn-amm", "nnd-amm"};
  /// occlusion: the clean-trained models also on the test features reconstructed by Eq.
  /// (4.3)-(4.4) (VISH features only)
  bool occlusion_reconstruction = true;
  int threads = 0;
  std::function<void(int64_t, int64_t)> progress;
  std::function<void(const std::string&)> log;  ///< one line of progress text
};

/// Per-joint errors of a row split by whether an occluder hid the joint in the test frame
/// (FrameMetadata::joint_occlusion 1) or it was visible (0); joints hidden by the body itself or
/// out of view count in neither. Means are NaN where no frame had the joint so.
struct HiddenVisibleErrors {
  std::array<double, kJointCount> hidden_m{}, visible_m{};  ///< mean error per joint, metres
  std::array<int, kJointCount> hidden_frames{}, visible_frames{};
  double hidden_mean_m = std::nan(""), visible_mean_m = std::nan("");  ///< over every joint
  long hidden_joints = 0, visible_joints = 0;
};

/// One feature x model under one protocol.
struct ExperimentRow {
  std::string feature;  ///< "VISH"
  std::string model;    ///< "knn" or "svm"
  int k = 0;            ///< k-NN's k, 0 for SVM
  std::string search;   ///< k-NN's index label ("hnsw+pca256"), empty for the exact search
  double recall = 0;    ///< with `search`: share of the exact k neighbours the index found
  PoseErrorReport report;
  /// chapter4: "non-occluded", "occluded" or "reconstructed"; occlusion: the training set,
  /// "clean", "occluded", "mix" or "clean+reconstructed"; empty elsewhere
  std::string variant = {};
  /// occlusion: the errors of hidden and of visible joints
  std::optional<HiddenVisibleErrors> visibility = {};
};

/// The occlusion study's test set behind a protocol.
struct OcclusionTestSet {
  double target = 0;  ///< the target occluded fraction
  std::string parts;  ///< the part group the occluders aimed at, "" = the whole body
  double tolerance = 0;
  /// The frames' measured occluded fractions (FrameMetadata::occluded_fraction).
  double measured_mean = 0, measured_min = 0, measured_max = 0;
  int within_tolerance = 0;  ///< frames with |measured - target| <= tolerance
};

/// One protocol's rows.
struct ProtocolResult {
  std::string name;         ///< "random-80-20", "cv5", "cross-body", "held-out-clips"
  std::string description;  ///< how it splits
  int train_frames = 0, test_frames = 0;
  std::vector<ExperimentRow> rows;                 ///< k-NN at options.k, the k sweep, SVM
  std::optional<OcclusionTestSet> occlusion = {};  ///< the occlusion study's test sets
};

struct ExperimentResult {
  std::string experiment;  ///< the registered name that produced it
  int frames = 0;
  std::vector<ProtocolResult> protocols;
  ExtractionReport extraction;
  std::vector<std::string> files;  ///< results.json and the PNGs written
  std::string text;  ///< tables the experiment prints beside the protocols' (chapter3: Table 3.2)
};

/// One feature extraction an experiment runs: the selected frames (options.selection) of
/// `scenario`, or of the experiment's own simulation when it has none, with `features`, into
/// out_dir/cache. Rendered with the simulation's seed.
struct ExtractionJob {
  std::string name;
  std::optional<Scenario> scenario;
  std::vector<FeatureSpec> features;
};

/// Every extraction an experiment will run with these options, in its order: what a sharded
/// extraction (feature_shards.h) extracts ahead, so that the experiment then reads them all
/// from the cache.
using ExtractionPlan = StatusOr<std::vector<ExtractionJob>> (*)(const Simulation& simulation,
                                                                const ExperimentOptions& options);

/// An experiment as registered: a name for the command line, a line of help, its runner, and
/// its extraction plan.
struct ExperimentInfo {
  const char* name;
  const char* description;
  StatusOr<ExperimentResult> (*run)(Simulation& simulation, const ExperimentOptions& options);
  ExtractionPlan plan;
};

/// Parses a --knn-index list: comma-separated KnnIndexSpec texts, e.g.
/// "index=hnsw,index=ivf;nprobe=8;pca=256", into options->knn_indexes. Labels must be unique.
Status ParseKnnIndexList(const std::string& text, ExperimentOptions* options);

/// Parses a --features list: comma-separated feature specs, each optionally "LABEL=SPEC"
/// (e.g. "VISH,VFH,VISH-kdtree=VISH:outlier_search=kdtree;frame_normals=0"), into
/// options->features and options->feature_labels. Labels must be unique.
Status ParseFeatureList(const std::string& text, ExperimentOptions* options);

/// Every registered experiment, in registration order (registry.cpp).
const std::vector<ExperimentInfo>& Experiments();
/// The experiment of that name; the message lists the names there are.
StatusOr<const ExperimentInfo*> FindExperiment(const std::string& name);

/// Checks the options every experiment shares (out folder, k, the k sweep) and creates the
/// out folder.
Status PrepareExperiment(const ExperimentOptions& options);
/// Runs options.experiment.
StatusOr<ExperimentResult> RunExperiment(Simulation& simulation, const ExperimentOptions& options);

/// The chapter-2 experiment (chapter2.cpp): VISH, VFH and AGEX x k-NN (with the k sweep) and SVM
/// under random 80/20, 5-fold CV, cross-body and held-out clips.
StatusOr<ExperimentResult> RunChapter2(Simulation& simulation, const ExperimentOptions& options);
StatusOr<std::vector<ExtractionJob>> PlanChapter2(const Simulation& simulation,
                                                  const ExperimentOptions& options);

/// The chapter-3 experiment (chapter3.cpp): VISH nearest neighbour, VISH + AMM and the full
/// system under the dissertation's protocol (options.trials trials of 5-fold CV) and under
/// held-out clips and cross-body.
StatusOr<ExperimentResult> RunChapter3(Simulation& simulation, const ExperimentOptions& options);
StatusOr<std::vector<ExtractionJob>> PlanChapter3(const Simulation& simulation,
                                                  const ExperimentOptions& options);
/// The VISH investigation (vish_analysis.cpp): the tail of VISH k-NN by action and sequence,
/// the nearest neighbour's distance by block, the cuboids' stability between frames, and the
/// plain against the block-scaled and relative-shape variants.
StatusOr<ExperimentResult> RunVishAnalysis(Simulation& simulation,
                                           const ExperimentOptions& options);
StatusOr<std::vector<ExtractionJob>> PlanVishAnalysis(const Simulation& simulation,
                                                      const ExperimentOptions& options);
/// The chapter-4 experiment (chapter4.cpp): AMM, NN-AMM and NND-AMM under the dissertation's
/// protocol and held-out clips (Table 4.2), the threshold sweep (Fig. 4.20-4.23), and
/// non-occluded, occluded and reconstructed VISH (Table 4.4) for cuboid and real occlusion.
StatusOr<ExperimentResult> RunChapter4(Simulation& simulation, const ExperimentOptions& options);
StatusOr<std::vector<ExtractionJob>> PlanChapter4(const Simulation& simulation,
                                                  const ExperimentOptions& options);
/// The occlusion robustness study (occlusion_study.cpp): estimators trained on clean, occluded
/// and mixed frames, tested on held-out clips at occluded fractions options.occlusion_levels
/// and with options.occlusion_parts hidden.
StatusOr<ExperimentResult> RunOcclusionStudy(Simulation& simulation,
                                             const ExperimentOptions& options);
StatusOr<std::vector<ExtractionJob>> PlanOcclusionStudy(const Simulation& simulation,
                                                        const ExperimentOptions& options);
/// Table 3.2 from a chapter-3 result: one line per protocol.
std::string FormatChapter3Table(const ExperimentResult& result);

}  // namespace posecast

// Private: the pieces of the chapter-4 experiment (chapter4.cpp): one fold of the three models,
// the rows, the tables and the figures.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/metrics.h"
#include "posecast/estimators/pose.h"
#include "posecast/estimators/protocols.h"
#include "posecast/experiments/experiment.h"

namespace posecast {

/// Leaf cuboids of the default 3 x 2 hierarchy (N_c of Sec. 4.4.1).
inline constexpr int kChapter4Leaves = 6;
/// The three models, in the order of every array below.
inline constexpr const char* kChapter4Models[3] = {"amm", "nn-amm", "nnd-amm"};

/// The scored frames and figures of one or more folds.
struct Chapter4Scores {
  std::array<std::vector<ScoredFrame>, 3> models;
  /// NND-AMM per threshold of Chapter4Setup (folds with `sweep` only).
  std::vector<std::vector<ScoredFrame>> sweep;
  /// Per threshold, the prototypes of every fold (sweep folds).
  std::vector<std::vector<int>> sweep_prototypes;
  std::vector<int> key_poses, prototypes;  ///< per fold: M and NND-AMM's H
  std::array<double, 3> train_seconds{};   ///< summed over folds
  std::array<double, 3> infer_ms{};        ///< per frame, one thread, batch 1 (timed folds)
  std::array<int, 3> trained{};
  std::vector<double> lambdas;      ///< reconstruction: the chosen regulariser per fold
  double reconstruction_error = 0;  ///< mean |x_r - x_n|^2 / |x_n|^2 over test frames
  double occluded_error = 0;        ///< the same for x_o
  int reconstruction_folds = 0;
};

struct Chapter4Setup {
  std::vector<double> thresholds;  ///< Fig. 4.20-4.23
  double threshold = 0.5;          ///< Table 4.2's
};

/// One fold: `features` the variant the models see; with `clean`, the variant is reconstructed
/// toward it first (Eq. 4.3-4.4, fitted on the fold's training frames).
struct Chapter4Fold {
  const TrainingSet* features = nullptr;
  const TrainingSet* clean = nullptr;
  DataSplit split;
  uint64_t seed = 0;
  bool sweep = false;  ///< also NND-AMM at every threshold
  bool time = false;   ///< also time single-frame inference
};

/// A Table 4.4 protocol: non-occluded, occluded and reconstructed scores.
struct Chapter4Variant {
  std::string protocol;
  std::array<Chapter4Scores, 3> scores;
  std::vector<double> lambdas;
  double reconstruction_error = 0, occluded_error = 0;
};

/// 0, 0.1, ..., 1.1 (the dissertation's range).
std::vector<double> Chapter4Thresholds();
Status RunChapter4Fold(const Chapter4Fold& fold, const ExperimentOptions& o,
                       const Chapter4Setup& setup, Chapter4Scores* out);
void AppendChapter4(const Chapter4Scores& from, Chapter4Scores* to);
/// Three rows (amm, nn-amm, nnd-amm) of `variant`.
Status AddChapter4Rows(const Chapter4Scores& s, const std::string& variant, ProtocolResult* p);
/// The scenario with the random box occluders hiding `fraction` of the body (two boxes), its
/// text hash marked so that its features are cached apart.
Scenario Chapter4RealOcclusionScenario(const Scenario& base, double fraction);
/// `clean`'s frames rendered again with random box occluders hiding `fraction` of the body.
StatusOr<TrainingSet> ExtractWithRealOccluders(Simulation& simulation, const ExperimentOptions& o,
                                               double fraction, const TrainingSet& clean,
                                               ExperimentResult* result);
std::string FormatChapter4Tables(const ExperimentResult& result, const Chapter4Scores& overall,
                                 const Chapter4Setup& setup,
                                 const std::vector<Chapter4Variant>& variants);
Status WriteChapter4Figures(const Chapter4Scores& overall, const Chapter4Scores& trial1,
                            const Chapter4Setup& setup,
                            const std::vector<Chapter4Variant>& variants,
                            const ExperimentOptions& o, ExperimentResult* result);

}  // namespace posecast

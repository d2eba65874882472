// Private: the pieces of the occlusion robustness study (occlusion_study.cpp): its training-set
// names, where its rows are found, and its tables and figures (occlusion_report.cpp).
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/experiments/experiment.h"
#include "posecast/scenarios/occlusion.h"

namespace posecast {

/// The training sets, in the order of every table: the scenario without occluders, the same
/// training clips with occlusion drawn per frame, and half of each.
inline constexpr const char* kOcclusionTrainings[3] = {"clean", "occluded", "mix"};
/// The clean-trained model tested on reconstructed features (Eq. 4.3-4.4).
inline constexpr const char* kOcclusionReconstructed = "clean+reconstructed";
/// The level the study's two figures are read at: the cut at 0.3 occlusion, the cost at 0.
inline constexpr double kOcclusionReportLevel = 0.3;

/// A fraction as the study names it, two decimals ("0.30").
std::string OcclusionFractionText(double f);

/// The scenario without any occluder (static, random, its occlusion block): the only
/// occlusion of the study is its own. Its text hash says so when anything was removed.
Scenario StudyBaseScenario(const Scenario& s);
/// The occlusion block of a study variant: the scenario's own kinds, tolerance, distances,
/// furniture, person and seed offset when it has a block (else box, cylinder, wall,
/// furniture), per frame; target and parts unset.
ScenarioOcclusion StudyOcclusionTemplate(const Scenario& s);
/// The occluded training set's block: targets uniform in [0, the largest test level].
ScenarioOcclusion StudyTrainingOcclusion(const ScenarioOcclusion& base, const ExperimentOptions& o);
/// A test set's block: target fixed, aimed at the part group `parts` ("" = the whole body).
StatusOr<ScenarioOcclusion> StudyTestOcclusion(const ScenarioOcclusion& base, double target,
                                               const std::string& parts);
/// The clips of `base` named in `clips` (by file stem), with `occlusion` (none: clean); the
/// text hash gets the variant's description, so each variant is cached apart.
Scenario StudyVariantScenario(const Scenario& base, const std::set<std::string>& clips,
                              const std::optional<ScenarioOcclusion>& occlusion);

/// The held-out-clips split of the study, planned from the sequences' frame lists without
/// rendering.
struct StudyClips {
  int frames = 0;  ///< selected frames of the scenario
  std::set<std::string> train, test;
  size_t train_frames = 0, test_frames = 0;
};
StatusOr<StudyClips> PlanStudyClips(const Simulation& simulation, const ExperimentOptions& o);

/// The whole-body test set whose target is nearest `level` (nullptr when there is none).
const ProtocolResult* OcclusionLevel(const ExperimentResult& result, double level);
/// The row of (feature, model, training set) in a test set, or nullptr.
const ExperimentRow* OcclusionRow(const ProtocolResult& test, const std::string& feature,
                                  const std::string& model, const std::string& training);

/// The study's text: per feature x model the error at 0 and at 0.3 for each training set, the
/// cut at 0.3 and the cost at 0 of occluded (and mixed) training against clean, the part-group
/// test sets, and the hidden and visible joints' errors. `notes` are printed first.
std::string FormatOcclusionTables(const ExperimentResult& result,
                                  const std::vector<std::string>& notes);

/// occlusion_error_vs_fraction.png (the first feature; one panel per model, one line per
/// training set) and occlusion_error_vs_fraction_<feature>.png for the others, and
/// occlusion_joint_errors.png (the first feature and model, per joint, hidden against visible,
/// clean against occluded training, over the whole-body test sets above 0); paths appended to
/// result->files.
Status WriteOcclusionFigures(const ExperimentOptions& options, ExperimentResult* result);

}  // namespace posecast

// Private: the pieces of the occlusion robustness study (occlusion_study.cpp): its training-set
// names, where its rows are found, and its tables and figures (occlusion_report.cpp).
#pragma once

#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/experiments/experiment.h"

namespace posecast {

/// The training sets, in the order of every table: the scenario without occluders, the same
/// training clips with occlusion drawn per frame, and half of each.
inline constexpr const char* kOcclusionTrainings[3] = {"clean", "occluded", "mix"};
/// The clean-trained model tested on reconstructed features (Eq. 4.3-4.4).
inline constexpr const char* kOcclusionReconstructed = "clean+reconstructed";
/// The level the study's two figures are read at: the cut at 0.3 occlusion, the cost at 0.
inline constexpr double kOcclusionReportLevel = 0.3;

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

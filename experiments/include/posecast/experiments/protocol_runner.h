// Evaluation protocols over a training set (estimators/protocols.h makes the splits) and the
// runner that trains and tests a feature's models under one of them.
#pragma once

#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"
#include "posecast/estimators/protocols.h"
#include "posecast/experiments/experiment.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// A named protocol: the test sets of its splits are scored together (5-fold CV tests every
/// frame once).
struct Protocol {
  std::string name, description;
  std::vector<DataSplit> splits;
};

/// The protocols of the chapter-2 experiment over `set`: random-80-20 (the dissertation's),
/// cv5 (when options.cross_validation), cross-body (when the scenario has two bodies) and
/// held-out-clips. A protocol the data cannot support is skipped with a line in *notes.
StatusOr<std::vector<Protocol>> StandardProtocols(const TrainingSet& set, const Scenario& scenario,
                                                  const ExperimentOptions& options,
                                                  std::vector<std::string>* notes);

/// A ProtocolResult with the protocol's name, description and frame counts, and no rows yet.
ProtocolResult StartProtocolResult(const Protocol& protocol);

/// Trains and tests one feature under a protocol: a k-NN row at options.k and at every k of
/// options.k_sweep (each k once), a k-NN row at options.k per options.knn_indexes, and an SVM
/// row when options.svm; appended to *rows.
Status RunKnnAndSvm(const TrainingSet& set, const std::string& feature, const Protocol& protocol,
                    const ExperimentOptions& options, std::vector<ExperimentRow>* rows);

/// Row i of `set` with an estimate of its pose, for EvaluatePoses.
ScoredFrame ScoredRow(const TrainingSet& set, int i, const Pose15& estimate);
/// Every row of `set` with its estimate (estimates[i] for row i).
std::vector<ScoredFrame> ScoredRows(const TrainingSet& set, const std::vector<Pose15>& estimates);

/// The row of (feature, model, k, search) in a protocol's result (k ignored for SVM; search ""
/// = the exact k-NN), or nullptr.
const ExperimentRow* FindRow(const ProtocolResult& protocol, const std::string& feature,
                             const std::string& model, int k, const std::string& search = "");
/// The features of a protocol's rows, in order of first appearance.
std::vector<std::string> FeaturesOf(const ProtocolResult& protocol);

}  // namespace posecast

// What an experiment shows: text tables in the dissertation's form, results.json, and PNG
// figures.
#pragma once

#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/experiments/experiment.h"

namespace posecast {

/// Tables in the form of Table 2.2 (k-NN at k) and Table 2.3 (SVM) for a protocol: one line per
/// test sequence and an overall line, "error (std)" in metres per feature; then the k sweep.
std::string FormatProtocolTables(const ProtocolResult& protocol, int k);

/// results.json's text: format "posecast-experiment", version 1, the frame selection, k, and
/// every protocol's rows with their per-sequence errors and zeta_2 curves.
std::string ExperimentJson(const ExperimentResult& result, const ExperimentOptions& options);

/// The figures of one protocol into options.out_dir: Fig. 2.11 (k-NN at options.k) and Fig. 2.13
/// (SVM) bar charts per test sequence, the Fig. 2.12 k sweep, and the zeta_2 curves; the paths
/// written are appended to *files.
Status WriteProtocolFigures(const ProtocolResult& protocol, const ExperimentOptions& options,
                            std::vector<std::string>* files);

}  // namespace posecast

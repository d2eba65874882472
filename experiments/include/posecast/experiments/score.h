// Scoring pose predictions against a generated sequence's ground truth (`posecast score`).
//
// Truth: a generated dataset (posecast/datasets/dataset.h): a sequence folder holding
// joints.csv or a folder of them. A joint whose world (or, for HDF5 predictions, camera)
// coordinates are empty or not finite has no ground truth.
//
// Predictions, either
//  - CSV with a header row and at least the columns frame, joint, world_x, world_y, world_z
//    (world metres), plus a `sequence` column (the sequence folder's name) when the truth holds
//    more than one sequence, and an optional `status` column: "ok", or "no_person" / "error"
//    for a frame the estimator gave no pose for (its coordinates may be empty; every row of
//    the frame says so), which is counted as not estimated rather than scored; or
//  - ITOP-style HDF5 (the file starts with HDF5's signature): dataset real_world_coordinates,
//    N x 15 x 3 float, ITOP's frame (x right, y up, z forward, metres = posecast's camera frame
//    with y negated). Row r is the r-th truth frame, sequences in name order, frames ascending;
//    it is compared with the truth's camera coordinates with y negated.
#pragma once

#include <array>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/dataset.h"
#include "posecast/estimators/metrics.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// Parsed predictions.
struct Predictions {
  std::string path;
  bool itop = false;  ///< true: HDF5 rows in ITOP's frame; false: CSV in world metres
  /// CSV: (sequence or "", frame) -> joints and which of them were given
  std::map<std::pair<std::string, int>, std::pair<Pose15, std::array<bool, kJointCount>>> csv;
  std::vector<Pose15> rows;  ///< HDF5: real_world_coordinates rows
  /// CSV: the (sequence or "", frame) the estimator gave no pose for (status not "ok")
  std::set<std::pair<std::string, int>> unestimated;
};

/// Reads a CSV or ITOP HDF5 prediction file (errors name the file, line and column).
StatusOr<Predictions> LoadPredictions(const std::string& path);

/// Pairs predictions with the truth frame by frame. Fails, naming them, when predictions lack a
/// frame or a joint that has ground truth, or name a frame or sequence the truth does not have.
StatusOr<std::vector<ScoredFrame>> MatchPredictions(const Dataset& truth,
                                                    const Predictions& predictions);

/// Dataset::Open + LoadPredictions + MatchPredictions + EvaluatePoses.
StatusOr<PoseErrorReport> ScorePredictions(const std::string& truth_dir,
                                           const std::string& predictions_path);

}  // namespace posecast

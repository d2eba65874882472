// A model's estimates of every frame of a generated dataset, as the prediction file `posecast
// score` reads: the CI user's loop is generate, `posecast estimate --sequence`, score.
//
// The CSV: header `sequence,frame,joint,world_x,world_y,world_z,status`, one row per frame and
// joint (ITOP order), world metres with 9 significant digits. A frame the model gave no pose
// for has its 15 rows with empty coordinates and status `no_person` (the pre-processed frame
// holds no person, CheckPersonCloud) or `error` (any other failure, reported beside the file),
// so that score counts it as not estimated instead of missing.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/dataset.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// One frame's estimate.
struct FrameEstimate {
  std::string sequence;
  int frame = 0;
  Status status;  ///< ok, kNoPerson or the failure
  Pose15 world;   ///< world metres when status is ok
};

/// Every frame of every sequence of `dataset`, in order, estimated with `model`: features
/// extracted on `threads` threads (0 = DefaultThreadCount(), one extractor each), the poses in
/// one batch. A frame that cannot be read or estimated is a FrameEstimate with its status, not
/// a failure of the call; `progress` gets (frames done, frames) as features are extracted.
StatusOr<std::vector<FrameEstimate>> EstimateDataset(
    const PoseModel& model, const Dataset& dataset, int threads = 0,
    const std::function<void(int64_t, int64_t)>& progress = {});

/// The CSV text of `estimates` (see the top of this file).
std::string PredictionsCsv(const std::vector<FrameEstimate>& estimates);

}  // namespace posecast

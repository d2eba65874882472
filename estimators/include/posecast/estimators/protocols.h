// Evaluation protocols: which frames train a model and which test it.
//
// The dissertation's protocols (Sec. 2.3) split frames at random: 5-fold cross-validation and an
// 80% / 20% train/test split. Neighbouring frames of one clip are nearly identical, so a random
// frame split lets k-NN find a test frame's neighbour in training; posecast adds two stricter
// protocols: train on one body and test on another, and hold out whole clips. Every function
// returns indices into the per-frame metadata, each list ascending, train and test disjoint.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// Frame indices of one train/test split.
struct DataSplit {
  std::vector<int> train;
  std::vector<int> test;
};

/// `folds`-fold cross-validation over n frames: the frames are shuffled with Rng(seed) and cut
/// into `folds` nearly equal parts (sizes differ by at most one); split f tests part f and trains
/// on the rest. Every frame is tested exactly once. Fails unless 2 <= folds <= n.
StatusOr<std::vector<DataSplit>> CrossValidationFolds(size_t n, int folds = 5,
                                                      uint64_t seed = 2016);

/// A random frame split: round(train_fraction * n) shuffled frames train, the rest test.
/// Fails unless 0 < train_fraction < 1 and both parts are non-empty.
StatusOr<DataSplit> RandomFrameSplit(size_t n, double train_fraction = 0.8, uint64_t seed = 2016);

/// Cross-body: frames of `train_body` train, frames of `test_body` test; frames of any other
/// body are in neither list. Fails when the bodies are equal or either has no frame.
StatusOr<DataSplit> CrossBodySplit(const std::vector<FrameMetadata>& meta,
                                   const std::string& train_body, const std::string& test_body);

/// Held-out clips: whole clips (all frames with the same clip name, on any body and in any
/// sequence) go to test, in an order shuffled with Rng(seed), until about `test_fraction` of the
/// frames are in test; a clip is held out only if another clip of its action stays in training,
/// so every tested action was seen in training. Fails when a frame has no clip or action, a clip
/// carries two actions, or no clip can be held out.
StatusOr<DataSplit> HeldOutClipSplit(const std::vector<FrameMetadata>& meta,
                                     double test_fraction = 0.2, uint64_t seed = 2016);

}  // namespace posecast

#include "posecast/estimators/protocols.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

// Fisher-Yates with posecast's own generator, so the order is the same on every platform
std::vector<int> Shuffled(size_t n, uint64_t seed) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.UniformInt(i)]);
  return order;
}

}  // namespace

StatusOr<std::vector<DataSplit>> CrossValidationFolds(size_t n, int folds, uint64_t seed) {
  if (folds < 2 || static_cast<size_t>(folds) > n) {
    return InvalidArgumentError("cross-validation: 'folds' must be in [2, " + std::to_string(n) +
                                "] for " + std::to_string(n) + " frames, got " +
                                std::to_string(folds));
  }
  const std::vector<int> order = Shuffled(n, seed);
  std::vector<int> fold_of(n);
  for (size_t p = 0; p < n; ++p) fold_of[order[p]] = static_cast<int>(p * folds / n);
  std::vector<DataSplit> splits(folds);
  for (size_t i = 0; i < n; ++i)
    for (int f = 0; f < folds; ++f)
      (fold_of[i] == f ? splits[f].test : splits[f].train).push_back(static_cast<int>(i));
  return splits;
}

StatusOr<DataSplit> RandomFrameSplit(size_t n, double train_fraction, uint64_t seed) {
  if (!(train_fraction > 0 && train_fraction < 1)) {
    return InvalidArgumentError("random split: 'train_fraction' must be in (0, 1), got " +
                                std::to_string(train_fraction));
  }
  const size_t train = static_cast<size_t>(std::llround(train_fraction * n));
  if (train == 0 || train == n) {
    return InvalidArgumentError("random split: " + std::to_string(n) + " frames at fraction " +
                                std::to_string(train_fraction) + " leave one part empty");
  }
  const std::vector<int> order = Shuffled(n, seed);
  DataSplit s;
  s.train.assign(order.begin(), order.begin() + train);
  s.test.assign(order.begin() + train, order.end());
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

StatusOr<DataSplit> CrossBodySplit(const std::vector<FrameMetadata>& meta,
                                   const std::string& train_body, const std::string& test_body) {
  if (train_body == test_body)
    return InvalidArgumentError("cross-body split: train and test body are both '" + train_body +
                                "'");
  DataSplit s;
  for (size_t i = 0; i < meta.size(); ++i) {
    if (meta[i].body == train_body) s.train.push_back(static_cast<int>(i));
    if (meta[i].body == test_body) s.test.push_back(static_cast<int>(i));
  }
  if (s.train.empty())
    return NotFoundError("cross-body split: no frame of body '" + train_body + "'");
  if (s.test.empty())
    return NotFoundError("cross-body split: no frame of body '" + test_body + "'");
  return s;
}

StatusOr<DataSplit> HeldOutClipSplit(const std::vector<FrameMetadata>& meta, double test_fraction,
                                     uint64_t seed) {
  if (!(test_fraction > 0 && test_fraction < 1)) {
    return InvalidArgumentError("held-out clips: 'test_fraction' must be in (0, 1), got " +
                                std::to_string(test_fraction));
  }
  std::map<std::string, std::string> action_of;  // clip -> action (sorted: a stable order)
  std::map<std::string, size_t> frames_of;
  for (size_t i = 0; i < meta.size(); ++i) {
    const FrameMetadata& m = meta[i];
    if (m.clip.empty() || m.action.empty()) {
      return InvalidArgumentError("held-out clips: frame " + std::to_string(i) + " (sequence '" +
                                  m.sequence + "') has no " + (m.clip.empty() ? "clip" : "action"));
    }
    auto [it, added] = action_of.emplace(m.clip, m.action);
    if (!added && it->second != m.action) {
      return InvalidArgumentError("held-out clips: clip '" + m.clip + "' is labelled both '" +
                                  it->second + "' and '" + m.action + "'");
    }
    ++frames_of[m.clip];
  }
  std::vector<std::string> clips;
  std::map<std::string, int> training_clips_of_action;
  for (const auto& [clip, action] : action_of) {
    clips.push_back(clip);
    ++training_clips_of_action[action];
  }
  const std::vector<int> order = Shuffled(clips.size(), seed);
  const double target = test_fraction * meta.size();
  size_t tested = 0;
  std::set<std::string> held_out;
  for (int c : order) {
    const std::string& clip = clips[c];
    const std::string& action = action_of[clip];
    if (tested >= target) break;
    // holding out the last training clip of an action would test an unseen action
    if (training_clips_of_action[action] < 2) continue;
    --training_clips_of_action[action];
    held_out.insert(clip);
    tested += frames_of[clip];
  }
  if (held_out.empty()) {
    return InvalidArgumentError(
        "held-out clips: no clip can be held out (every action has a single clip)");
  }
  DataSplit s;
  for (size_t i = 0; i < meta.size(); ++i)
    (held_out.count(meta[i].clip) ? s.test : s.train).push_back(static_cast<int>(i));
  return s;
}

}  // namespace posecast

#include "posecast/experiments/protocol_runner.h"

#include <algorithm>
#include <set>

#include "posecast/estimators/knn.h"
#include "posecast/estimators/svm.h"

namespace posecast {
namespace {

FeatureMatrix Rows(const FeatureMatrix& f, const std::vector<int>& idx) {
  FeatureMatrix out(static_cast<Eigen::Index>(idx.size()), f.cols());
  for (size_t i = 0; i < idx.size(); ++i) out.row(i) = f.row(idx[i]);
  return out;
}

}  // namespace

ScoredFrame ScoredRow(const TrainingSet& set, int i, const Pose15& estimate) {
  ScoredFrame s;
  s.sequence = set.meta[i].sequence;
  s.frame = set.meta[i].frame;
  s.truth = set.poses[i];
  s.estimate = estimate;
  return s;
}

std::vector<ScoredFrame> ScoredRows(const TrainingSet& set, const std::vector<Pose15>& estimates) {
  std::vector<ScoredFrame> out;
  out.reserve(set.size());
  for (size_t i = 0; i < set.size(); ++i)
    out.push_back(ScoredRow(set, static_cast<int>(i), estimates[i]));
  return out;
}

StatusOr<std::vector<Protocol>> StandardProtocols(const TrainingSet& set, const Scenario& scenario,
                                                  const ExperimentOptions& o,
                                                  std::vector<std::string>* notes) {
  std::vector<Protocol> out;
  const size_t n = set.size();
  {
    POSECAST_ASSIGN_OR_RETURN(DataSplit s, RandomFrameSplit(n, 0.8, o.split_seed));
    out.push_back(
        {"random-80-20", "the dissertation's: 80% of the frames at random train, 20% test", {s}});
  }
  if (o.cross_validation) {
    POSECAST_ASSIGN_OR_RETURN(std::vector<DataSplit> folds,
                              CrossValidationFolds(n, 5, o.split_seed));
    out.push_back(
        {"cv5", "5-fold cross-validation over random frames; every frame tested once", folds});
  }
  if (scenario.bodies.size() >= 2) {
    const std::string a = scenario.bodies[0].name, b = scenario.bodies[1].name;
    StatusOr<DataSplit> s = CrossBodySplit(set.meta, a, b);
    if (s.ok())
      out.push_back({"cross-body", "train on body '" + a + "', test on body '" + b + "'", {*s}});
    else
      notes->push_back("cross-body protocol skipped: " + s.status().message());
  }
  StatusOr<DataSplit> h = HeldOutClipSplit(set.meta, 0.2, o.split_seed);
  if (h.ok()) {
    std::set<std::string> clips;
    for (int i : h->test) clips.insert(set.meta[i].clip);
    std::string list;
    for (const std::string& c : clips) list += (list.empty() ? "" : ", ") + c;
    out.push_back(
        {"held-out-clips",
         "whole clips held out for test (" + list + "), another clip of each tested action trains",
         {*h}});
  } else {
    notes->push_back("held-out-clips protocol skipped: " + h.status().message());
  }
  return out;
}

Status RunKnnAndSvm(const TrainingSet& set, const std::string& feature, const Protocol& p,
                    const ExperimentOptions& o, std::vector<ExperimentRow>* rows) {
  std::vector<int> ks = o.k_sweep;
  ks.insert(ks.begin(), o.k);
  const int kmax = *std::max_element(ks.begin(), ks.end());
  std::vector<std::vector<ScoredFrame>> knn(ks.size()), svm, indexed(o.knn_indexes.size());
  std::vector<int> found(o.knn_indexes.size(), 0);
  std::vector<bool> skipped(o.knn_indexes.size(), false);
  int wanted = 0;
  if (o.svm) svm.resize(1);
  for (const DataSplit& split : p.splits) {
    std::vector<Pose15> train_poses;
    for (int i : split.train) train_poses.push_back(set.poses[i]);
    const FeatureMatrix train = Rows(set.features, split.train);
    const FeatureMatrix test = Rows(set.features, split.test);
    const int kk = std::min<int>(kmax, static_cast<int>(split.train.size()));
    POSECAST_ASSIGN_OR_RETURN(KnnPoseEstimator est,
                              KnnPoseEstimator::Train(train, train_poses, kk));
    KnnSearchOptions so;
    so.threads = o.threads;
    POSECAST_ASSIGN_OR_RETURN(auto nbrs, est.Neighbours(test, so));
    for (size_t q = 0; q < split.test.size(); ++q) {
      for (size_t ki = 0; ki < ks.size(); ++ki) {
        std::vector<int> idx;
        for (int r = 0; r < std::min<int>(ks[ki], static_cast<int>(nbrs[q].size())); ++r)
          idx.push_back(nbrs[q][r].index);
        knn[ki].push_back(ScoredRow(set, split.test[q], MeanPose(train_poses, idx)));
      }
    }
    // each index at the tables' k, scored against the exact neighbours found above
    const int k = std::min<int>(o.k, static_cast<int>(split.train.size()));
    for (size_t q = 0; q < split.test.size(); ++q) wanted += k;
    for (size_t v = 0; v < o.knn_indexes.size(); ++v) {
      // a PCA as wide as the feature (AGEX) or wider than the training set does not apply, nor
      // IVF-PQ's 8-bit codebooks to fewer than 256 training rows
      const int pca = o.knn_indexes[v].pca;
      const bool few_for_pq = o.knn_indexes[v].kind == KnnIndexKind::kIvfPq && train.rows() < 256;
      if (few_for_pq || (pca > 0 && (pca >= train.cols() || pca > train.rows()))) {
        skipped[v] = true;
        continue;
      }
      StatusOr<KnnPoseEstimator> ie =
          KnnPoseEstimator::Train(train, train_poses, k, o.knn_indexes[v]);
      if (!ie.ok())
        return ie.status().WithContext(p.name + ": k-NN " + o.knn_indexes[v].Label() + " on " +
                                       feature);
      POSECAST_ASSIGN_OR_RETURN(auto got, ie->Neighbours(test, so));
      for (size_t q = 0; q < split.test.size(); ++q) {
        std::vector<int> idx;
        for (const Neighbour& nb : got[q]) {
          idx.push_back(nb.index);
          for (int r = 0; r < k; ++r) found[v] += nbrs[q][r].index == nb.index;
        }
        indexed[v].push_back(ScoredRow(set, split.test[q], MeanPose(train_poses, idx)));
      }
    }
    if (o.svm) {
      SvmOptions sopt;
      sopt.kmeans.threads = o.threads;
      StatusOr<SvmPoseEstimator> s = SvmPoseEstimator::Train(train, train_poses, sopt);
      if (!s.ok()) return s.status().WithContext(p.name + ": SVM on " + feature);
      POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> e, s->Estimate(test, o.threads));
      for (size_t q = 0; q < split.test.size(); ++q)
        svm[0].push_back(ScoredRow(set, split.test[q], e[q]));
    }
  }
  std::set<int> done;
  for (size_t ki = 0; ki < ks.size(); ++ki) {
    if (!done.insert(ks[ki]).second) continue;
    ExperimentRow row{feature, "knn", ks[ki], "", 0, {}};
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(knn[ki]));
    rows->push_back(std::move(row));
  }
  for (size_t v = 0; v < o.knn_indexes.size(); ++v) {
    if (skipped[v]) continue;
    ExperimentRow row{feature, "knn", o.k, o.knn_indexes[v].Label(), 0, {}};
    row.recall = wanted > 0 ? static_cast<double>(found[v]) / wanted : 0;
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(indexed[v]));
    rows->push_back(std::move(row));
  }
  if (o.svm) {
    ExperimentRow row{feature, "svm", 0, "", 0, {}};
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(svm[0]));
    rows->push_back(std::move(row));
  }
  return Status::Ok();
}

ProtocolResult StartProtocolResult(const Protocol& p) {
  ProtocolResult pr;
  pr.name = p.name;
  pr.description = p.description;
  for (const DataSplit& s : p.splits) pr.test_frames += static_cast<int>(s.test.size());
  pr.train_frames = static_cast<int>(p.splits[0].train.size());
  return pr;
}

const ExperimentRow* FindRow(const ProtocolResult& p, const std::string& feature,
                             const std::string& model, int k, const std::string& search) {
  for (const ExperimentRow& r : p.rows)
    if (r.feature == feature && r.model == model && (model == "svm" || r.k == k) &&
        r.search == search)
      return &r;
  return nullptr;
}

std::vector<std::string> FeaturesOf(const ProtocolResult& p) {
  std::vector<std::string> out;
  for (const ExperimentRow& r : p.rows)
    if (std::find(out.begin(), out.end(), r.feature) == out.end()) out.push_back(r.feature);
  return out;
}

}  // namespace posecast

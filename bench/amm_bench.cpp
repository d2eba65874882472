// The action-mixture model's cost against the k-NN baseline, in one run on the same VISH
// features: VISH of every N-th frame of the default scenario (rendered with every ToF effect),
// a random 20 : 30 : 40 split into the human-pose, refinement and action databases, then
//  - training time of k-NN (k = 3, exact) and of the AMM (bagged CART, DTW, action chain) and the
//    kinematic model;
//  - inference per frame beyond feature extraction: k-NN, AMM, AMM + kinematic (median over the
//    held-out frames, one thread);
//  - how the AMM's inference and training grow with the human-pose database's size (1/4, 1/2,
//    all of it) and with the number of actions (the frames of the first 2, 4, ... actions).
//
//   posecast_bench_amm [every] [trees] [features_per_split]   (defaults 4, 25 and -1 = sqrt(D),
//   the AMM's default; 0 = every dimension, the dissertation's bagging)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "posecast/core/rng.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/kinematic.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/metrics.h"
#include "posecast/experiments/extraction.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

#include "bench_json.h"

using namespace posecast;

namespace {

double Seconds(const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Split {
  TrainingSet poses, refinement, actions, test;
};

// 20 : 30 : 40 : 10 at random (Sec. 3.4), the rows of each part in their original order
Split RandomSplit(const TrainingSet& set, uint64_t seed) {
  std::vector<int> rows(set.size());
  std::iota(rows.begin(), rows.end(), 0);
  Rng rng(seed);
  for (size_t i = rows.size(); i > 1; --i) std::swap(rows[i - 1], rows[rng.UniformInt(i)]);
  const size_t n = rows.size();
  const size_t a = n * 2 / 10, b = n * 5 / 10, c = n * 9 / 10;
  auto part = [&](size_t lo, size_t hi) {
    std::vector<int> r(rows.begin() + lo, rows.begin() + hi);
    std::sort(r.begin(), r.end());
    return SelectRows(set, r);
  };
  return {part(0, a), part(a, b), part(b, c), part(c, n)};
}

// the rows whose action is among `keep`
TrainingSet WithActions(const TrainingSet& set, const std::set<std::string>& keep) {
  std::vector<int> rows;
  for (size_t i = 0; i < set.size(); ++i)
    if (keep.count(set.meta[i].action)) rows.push_back(static_cast<int>(i));
  return SelectRows(set, rows);
}

// median per-frame inference of `fn` over the test rows
double PerFrameMs(const TrainingSet& test, const std::function<void(const Eigen::VectorXf&)>& fn) {
  std::vector<double> t;
  for (size_t q = 0; q < test.size(); ++q) {
    const Eigen::VectorXf x = test.features.row(static_cast<Eigen::Index>(q)).transpose();
    t.push_back(1e3 * Seconds([&] { fn(x); }));
  }
  return Median(t);
}

}  // namespace

int main(int argc, char** argv) {
  const int every = argc > 1 ? std::max(1, std::atoi(argv[1])) : 4;
  const int trees = argc > 2 ? std::max(1, std::atoi(argv[2])) : 25;
  const int subspace = argc > 3 ? std::max(-1, std::atoi(argv[3])) : -1;
  auto scenario = DefaultScenario();
  if (!scenario.ok()) {
    std::fprintf(stderr, "posecast_bench_amm: %s\n", scenario.status().ToString().c_str());
    return 1;
  }
  auto sim = Simulation::Create(*scenario, SimulationOptions{});
  auto spec = FeatureSpec::Parse("VISH");
  if (!sim.ok() || !spec.ok()) return 1;
  ExtractionOptions eo;
  eo.selection.every = every;
  std::vector<TrainingSet> sets;
  const double extract_s = Seconds([&] {
    auto s = ExtractScenarioFeatures(**sim, {*spec}, eo);
    if (s.ok()) sets = std::move(s).value();
  });
  if (sets.empty()) return 1;
  const TrainingSet& all = sets[0];
  std::set<std::string> action_names;
  for (const FrameMetadata& m : all.meta) action_names.insert(m.action);
  std::printf(
      "VISH of every %d-th frame of the default scenario: %zu frames, %zu actions, %d "
      "values each (%.1f s to render and extract)\n",
      every, all.size(), action_names.size(), all.dimension(), extract_s);
  const Split split = RandomSplit(all, 2016);
  AmmOptions o;
  o.bagging.trees = trees;
  o.bagging.cart.features_per_split = subspace;

  // training
  KnnPoseEstimator knn;
  const double knn_train_s = Seconds([&] {
    auto k = KnnPoseEstimator::Train(split.poses.features, split.poses.poses, 3);
    if (k.ok()) knn = std::move(k).value();
  });
  StatusOr<ActionMixtureModel> amm = InvalidArgumentError("not trained");
  const double amm_train_s =
      Seconds([&] { amm = ActionMixtureModel::Train(split.poses, split.actions, o); });
  StatusOr<KinematicModel> km = InvalidArgumentError("not trained");
  const double km_train_s = Seconds([&] { km = KinematicModel::Fit(split.refinement.poses); });
  if (!amm.ok() || !km.ok()) {
    std::fprintf(stderr, "posecast_bench_amm: %s\n",
                 (!amm.ok() ? amm.status() : km.status()).ToString().c_str());
    return 1;
  }
  std::printf("databases: %zu key poses, %zu refinement, %zu action, %zu test frames; %d trees\n",
              split.poses.size(), split.refinement.size(), split.actions.size(), split.test.size(),
              trees);
  std::printf("training: k-NN %.4f s, AMM %.2f s (%.0fx k-NN), kinematic model %.4f s\n",
              knn_train_s, amm_train_s, amm_train_s / std::max(1e-9, knn_train_s), km_train_s);

  // inference per frame, beyond feature extraction
  KnnSearchOptions one;
  one.threads = 1;
  const double knn_ms = PerFrameMs(split.test, [&](const Eigen::VectorXf& x) {
    FeatureMatrix q = x.transpose();
    (void)knn.Estimate(q, one);
  });
  const double amm_ms =
      PerFrameMs(split.test, [&](const Eigen::VectorXf& x) { (void)amm->Estimate(x); });
  const double full_ms = PerFrameMs(split.test, [&](const Eigen::VectorXf& x) {
    auto e = amm->Estimate(x);
    if (e.ok()) (void)km->Refine(e->pose);
  });
  std::printf(
      "inference per frame (1 thread, median of %zu): k-NN %.3f ms, AMM %.3f ms (%.2fx), "
      "AMM + kinematic %.3f ms (%.2fx)\n",
      split.test.size(), knn_ms, amm_ms, amm_ms / knn_ms, full_ms, full_ms / knn_ms);

  // accuracy on the held-out frames, one random split (one trial, not the dissertation's
  // 10 x 5-fold protocol): zeta_1 of Eq. (3.27) for nearest neighbour, AMM and AMM + kinematic
  auto knn1 = KnnPoseEstimator::Train(split.poses.features, split.poses.poses, 1);
  if (!knn1.ok()) return 1;
  std::vector<ScoredFrame> s_nn, s_amm, s_full, s_in_voted, s_in_true, s_whole, s_map;
  int classified = 0, nn_classified = 0;
  const AmmDatabase& db = amm->database();
  // the nearest key pose among those of one action (the AMM's limit of a decisive vote), or of
  // every action when `action` < 0
  auto nearest_of = [&](const Eigen::VectorXf& x, int action) {
    int best = -1;
    float best_d = 0;
    for (Eigen::Index k = 0; k < db.features.rows(); ++k) {
      if (action >= 0 && db.actions[k] != action) continue;
      const float d = (db.features.row(k).transpose() - x).squaredNorm();
      if (best < 0 || d < best_d) best = static_cast<int>(k), best_d = d;
    }
    return best;
  };
  for (size_t q = 0; q < split.test.size(); ++q) {
    const Eigen::VectorXf x = split.test.features.row(static_cast<Eigen::Index>(q)).transpose();
    FeatureMatrix row = x.transpose();
    auto nn = knn1->Estimate(row, one);
    auto e = amm->Estimate(x);
    if (!nn.ok() || !e.ok()) return 1;
    ScoredFrame f;
    f.sequence = split.test.meta[q].sequence;
    f.frame = split.test.meta[q].frame;
    f.truth = split.test.poses[q];
    f.estimate = (*nn)[0];
    s_nn.push_back(f);
    f.estimate = e->pose;
    s_amm.push_back(f);
    f.estimate = km->Refine(e->pose);
    s_full.push_back(f);
    // the kinematic model's own pose, without Sec. 3.3's averaging with the estimate
    f.estimate = km->MostLikelyPose(e->pose);
    s_map.push_back(f);
    // Eq. (3.19) normalised over the whole database instead of each action's key poses: each
    // base distribution divided by its sum over every key pose (Z_a cancels)
    {
      Eigen::VectorXd d(db.features.rows());
      for (Eigen::Index k = 0; k < d.size(); ++k)
        d(k) = (db.features.row(k).transpose() - x).cast<double>().norm();
      const Eigen::MatrixXd base = amm->BaseDistributions(d);
      Eigen::VectorXd post = Eigen::VectorXd::Zero(d.size());
      for (Eigen::Index a = 0; a < base.cols(); ++a) {
        const double sum = base.col(a).sum();
        if (sum > 0) post += e->action_votes(a) * base.col(a) / sum;
      }
      Eigen::Index best = 0;
      post.maxCoeff(&best);
      f.estimate = db.poses[best];
      s_whole.push_back(f);
    }
    Eigen::Index voted = 0;
    e->action_votes.maxCoeff(&voted);
    const auto& names = amm->actions();
    const int truth = static_cast<int>(
        std::find(names.begin(), names.end(), split.test.meta[q].action) - names.begin());
    classified += voted == truth;
    // the action of the nearest key pose: what 1-NN implicitly classifies
    nn_classified += db.actions[nearest_of(x, -1)] == truth;
    const int kv = nearest_of(x, static_cast<int>(voted)), kt = nearest_of(x, truth);
    f.estimate = kv >= 0 ? db.poses[kv] : (*nn)[0];
    s_in_voted.push_back(f);
    f.estimate = kt >= 0 ? db.poses[kt] : (*nn)[0];
    s_in_true.push_back(f);
  }
  auto r_nn = EvaluatePoses(s_nn), r_amm = EvaluatePoses(s_amm), r_full = EvaluatePoses(s_full);
  if (!r_nn.ok() || !r_amm.ok() || !r_full.ok()) return 1;
  const double z_nn = r_nn->overall.zeta1_m, z_amm = r_amm->overall.zeta1_m,
               z_full = r_full->overall.zeta1_m;
  std::printf(
      "zeta_1 on the %zu held-out frames (one random split): VISH 1-NN %.4f m, VISH+AMM "
      "%.4f m (%+.1f %%), AMM + kinematic %.4f m (%+.1f %%)\n",
      split.test.size(), z_nn, z_amm, 100 * (z_amm / z_nn - 1), z_full, 100 * (z_full / z_nn - 1));

  const double z_voted = EvaluatePoses(s_in_voted)->overall.zeta1_m;
  const double z_true = EvaluatePoses(s_in_true)->overall.zeta1_m;
  const double accuracy = static_cast<double>(classified) / std::max<size_t>(1, split.test.size());
  const double nn_accuracy =
      static_cast<double>(nn_classified) / std::max<size_t>(1, split.test.size());
  const double z_whole = EvaluatePoses(s_whole)->overall.zeta1_m;
  const double z_map = EvaluatePoses(s_map)->overall.zeta1_m;
  std::printf(
      "  variants: Eq. (3.19) normalised over the whole database %.4f m; the kinematic "
      "model's pose without the averaging %.4f m\n",
      z_whole, z_map);
  std::printf(
      "  the bagged trees vote the true action for %.1f %% of them; 1-NN among the key "
      "poses of the most voted action %.4f m, of the true action %.4f m; the nearest key pose "
      "has the true action for %.1f %%\n",
      100 * accuracy, z_voted, z_true, 100 * nn_accuracy);

  posecast::bench::JsonLine json("amm");
  json.Add("zeta1_amm_whole_database_m", z_whole).Add("zeta1_kinematic_only_m", z_map);

  json.Add("classifier_accuracy", accuracy)
      .Add("nearest_key_pose_action_accuracy", nn_accuracy)
      .Add("zeta1_nn_in_voted_action_m", z_voted)
      .Add("zeta1_nn_in_true_action_m", z_true);
  json.Add("zeta1_nn_m", z_nn).Add("zeta1_amm_m", z_amm).Add("zeta1_amm_kinematic_m", z_full);
  json.Add("frames", static_cast<double>(all.size()))
      .Add("actions", static_cast<double>(action_names.size()))
      .Add("key_poses", static_cast<double>(split.poses.size()))
      .Add("knn_train_s", knn_train_s)
      .Add("amm_train_s", amm_train_s)
      .Add("kinematic_train_s", km_train_s)
      .Add("knn_ms", knn_ms)
      .Add("amm_ms", amm_ms)
      .Add("amm_kinematic_ms", full_ms)
      .Add("amm_over_knn_time", amm_ms / knn_ms);

  // growth with the human-pose database (the action database fixed)
  std::printf(
      "\nhuman-pose database size: key poses, AMM ms/frame, k-NN ms/frame, AMM training s\n");
  for (int part : {4, 2, 1}) {
    std::vector<int> rows;
    for (size_t i = 0; i < split.poses.size(); i += part) rows.push_back(static_cast<int>(i));
    const TrainingSet db = SelectRows(split.poses, rows);
    StatusOr<ActionMixtureModel> m = InvalidArgumentError("");
    const double train_s = Seconds([&] { m = ActionMixtureModel::Train(db, split.actions, o); });
    auto k = KnnPoseEstimator::Train(db.features, db.poses, 3);
    if (!m.ok() || !k.ok()) return 1;
    const double a =
        PerFrameMs(split.test, [&](const Eigen::VectorXf& x) { (void)m->Estimate(x); });
    const double b = PerFrameMs(split.test, [&](const Eigen::VectorXf& x) {
      FeatureMatrix q = x.transpose();
      (void)k->Estimate(q, one);
    });
    std::printf("  %6zu  %.3f  %.3f  %.2f\n", db.size(), a, b, train_s);
    json.Add("db_" + std::to_string(db.size()) + "_amm_ms", a)
        .Add("db_" + std::to_string(db.size()) + "_knn_ms", b);
  }

  // growth with the number of actions
  std::printf("\nactions: count, frames, AMM ms/frame, AMM training s\n");
  std::vector<std::string> names(action_names.begin(), action_names.end());
  for (size_t count = 2; count <= names.size();
       count = count * 2 > names.size() && count < names.size() ? names.size() : count * 2) {
    const std::set<std::string> keep(names.begin(), names.begin() + count);
    const TrainingSet poses = WithActions(split.poses, keep),
                      actions = WithActions(split.actions, keep);
    const TrainingSet test = WithActions(split.test, keep);
    StatusOr<ActionMixtureModel> m = InvalidArgumentError("");
    const double train_s = Seconds([&] { m = ActionMixtureModel::Train(poses, actions, o); });
    if (!m.ok()) return 1;
    const double a = PerFrameMs(test, [&](const Eigen::VectorXf& x) { (void)m->Estimate(x); });
    std::printf("  %2zu  %6zu  %.3f  %.2f\n", count, poses.size() + actions.size(), a, train_s);
    json.Add("actions_" + std::to_string(count) + "_amm_ms", a)
        .Add("actions_" + std::to_string(count) + "_train_s", train_s);
    if (count == names.size()) break;
  }
  json.Print();
  return 0;
}

#include "posecast/estimators/amm.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

// per action, its sequences as row lists in frame order
std::vector<std::vector<std::vector<int>>> SequencesByAction(
    const std::vector<int>& actions, const std::vector<std::string>& sequence_of,
    const std::vector<int>& order, int action_count) {
  std::vector<std::map<std::string, std::vector<int>>> by_name(action_count);
  for (size_t r = 0; r < actions.size(); ++r)
    by_name[actions[r]][sequence_of[r]].push_back(static_cast<int>(r));
  std::vector<std::vector<std::vector<int>>> out(action_count);
  for (int a = 0; a < action_count; ++a)
    for (auto& [name, rows] : by_name[a]) {
      std::stable_sort(rows.begin(), rows.end(), [&](int x, int y) { return order[x] < order[y]; });
      out[a].push_back(rows);
    }
  return out;
}

// the Euclidean distances between rows `a` and rows `b` of `f`
Eigen::MatrixXd RowDistances(const Eigen::Ref<const FeatureMatrix>& f, const std::vector<int>& a,
                             const std::vector<int>& b) {
  FeatureMatrix fa(a.size(), f.cols()), fb(b.size(), f.cols());
  for (size_t i = 0; i < a.size(); ++i) fa.row(i) = f.row(a[i]);
  for (size_t j = 0; j < b.size(); ++j) fb.row(j) = f.row(b[j]);
  const Eigen::VectorXf na = fa.rowwise().squaredNorm(), nb = fb.rowwise().squaredNorm();
  Eigen::MatrixXf g = fa * fb.transpose();
  Eigen::MatrixXd d(a.size(), b.size());
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    for (Eigen::Index j = 0; j < d.cols(); ++j)
      d(i, j) = std::sqrt(std::max(0.0, static_cast<double>(na(i)) + nb(j) - 2.0 * g(i, j)));
  return d;
}

}  // namespace

StatusOr<Eigen::MatrixXd> ActionDtwMatrix(const Eigen::Ref<const FeatureMatrix>& features,
                                          const std::vector<int>& actions,
                                          const std::vector<std::string>& sequence_of,
                                          const std::vector<int>& order, int action_count,
                                          int threads) {
  const size_t n = static_cast<size_t>(features.rows());
  if (actions.size() != n || sequence_of.size() != n || order.size() != n)
    return InvalidArgumentError("action DTW: actions, sequences and orders need one entry per row");
  for (int a : actions)
    if (a < 0 || a >= action_count)
      return InvalidArgumentError("action DTW: action " + std::to_string(a) + " not in [0, " +
                                  std::to_string(action_count) + ")");
  const auto seqs = SequencesByAction(actions, sequence_of, order, action_count);
  for (int a = 0; a < action_count; ++a)
    if (seqs[a].empty())
      return InvalidArgumentError("action DTW: action " + std::to_string(a) + " has no frames");
  // every pair of sequences of different actions, i < j (DTW is symmetric)
  struct Pair {
    int i, j;
    size_t s, t;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < action_count; ++i)
    for (int j = i + 1; j < action_count; ++j)
      for (size_t s = 0; s < seqs[i].size(); ++s)
        for (size_t t = 0; t < seqs[j].size(); ++t) pairs.push_back({i, j, s, t});
  std::vector<double> value(pairs.size(), 0.0);
  std::vector<Status> status(pairs.size());
  ParallelFor(
      pairs.size(),
      [&](size_t p0, size_t p1) {
        for (size_t p = p0; p < p1; ++p) {
          const Pair& q = pairs[p];
          StatusOr<double> d =
              NormalisedDtwFromCosts(RowDistances(features, seqs[q.i][q.s], seqs[q.j][q.t]));
          if (d.ok())
            value[p] = *d;
          else
            status[p] = d.status();
        }
      },
      threads, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  Eigen::MatrixXd dtw = Eigen::MatrixXd::Zero(action_count, action_count);
  Eigen::MatrixXd count = Eigen::MatrixXd::Zero(action_count, action_count);
  for (size_t p = 0; p < pairs.size(); ++p) {
    dtw(pairs[p].i, pairs[p].j) += value[p];
    count(pairs[p].i, pairs[p].j) += 1;
  }
  for (int i = 0; i < action_count; ++i)
    for (int j = i + 1; j < action_count; ++j) {
      dtw(i, j) /= count(i, j);
      dtw(j, i) = dtw(i, j);
    }
  return dtw;
}

StatusOr<AmmDatabaseRows> DrawAmmDatabaseRows(std::vector<int> rows, size_t pose_count,
                                              size_t refinement_count, uint64_t seed) {
  const size_t n = rows.size();
  if (pose_count < 1 || pose_count + refinement_count >= n)
    return InvalidArgumentError("AMM: " + std::to_string(n) +
                                " training frames are too few for its three databases");
  Rng rng = Rng::Stream(seed, 0x4D4D);
  for (size_t i = n; i > 1; --i) std::swap(rows[i - 1], rows[rng.UniformInt(i)]);
  auto part = [&](size_t b, size_t e) {
    std::vector<int> r(rows.begin() + static_cast<long>(b), rows.begin() + static_cast<long>(e));
    std::sort(r.begin(), r.end());
    return r;
  };
  const size_t split = pose_count + refinement_count;
  return AmmDatabaseRows{part(0, pose_count), part(pose_count, split), part(split, n)};
}

StatusOr<AmmDatabases> DrawAmmDatabases(const TrainingSet& set, std::vector<int> rows,
                                        size_t pose_count, size_t refinement_count, uint64_t seed) {
  POSECAST_ASSIGN_OR_RETURN(
      const AmmDatabaseRows r,
      DrawAmmDatabaseRows(std::move(rows), pose_count, refinement_count, seed));
  return AmmDatabases{SelectRows(set, r.poses), SelectRows(set, r.refinement),
                      SelectRows(set, r.actions)};
}

StatusOr<ActionMixtureModel> ActionMixtureModel::FromParts(std::vector<std::string> actions,
                                                           AmmDatabase database,
                                                           BaggedTrees classifier,
                                                           ActionChain chain,
                                                           const AmmOptions& options) {
  const int n = static_cast<int>(actions.size());
  const size_t m = static_cast<size_t>(database.features.rows());
  if (n < 1) return InvalidArgumentError("AMM: no actions");
  if (m == 0) return InvalidArgumentError("AMM: the human-pose database is empty");
  if (database.poses.size() != m || database.actions.size() != m)
    return InvalidArgumentError("AMM: the database needs one pose and one action per feature row");
  for (int a : database.actions)
    if (a < 0 || a >= n)
      return InvalidArgumentError("AMM: a key pose's action " + std::to_string(a) +
                                  " is not in [0, " + std::to_string(n) + ")");
  if (classifier.classes != n || chain.q.rows() != n)
    return InvalidArgumentError("AMM: the classifier and the chain must have " + std::to_string(n) +
                                " actions");
  if (!(options.z > 0) || !(options.u_f >= 0) || !(options.u_a >= 0) ||
      options.u_f + options.u_a <= 0 || options.top_actions < 0)
    return InvalidArgumentError(
        "AMM: expected z > 0, u_f, u_a >= 0 (not both 0) and top_actions >= 0");
  ActionMixtureModel model;
  model.actions_ = std::move(actions);
  model.database_ = std::move(database);
  model.squared_norms_ = model.database_.features.rowwise().squaredNorm();
  model.classifier_ = std::move(classifier);
  model.chain_ = std::move(chain);
  model.options_ = options;
  return model;
}

StatusOr<ActionMixtureModel> ActionMixtureModel::Train(const TrainingSet& poses,
                                                       const TrainingSet& actions,
                                                       const AmmOptions& options) {
  if (poses.meta.size() != poses.size() || actions.meta.size() != actions.size())
    return InvalidArgumentError("AMM: both databases need per-frame metadata (action labels)");
  if (actions.size() == 0) return InvalidArgumentError("AMM: the action database is empty");
  if (poses.dimension() != actions.dimension())
    return InvalidArgumentError("AMM: the databases' features differ in dimension");
  std::vector<std::string> names;
  for (const TrainingSet* set : {&poses, &actions})
    for (const FrameMetadata& m : set->meta) names.push_back(m.action);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  auto index_of = [&](const std::string& a) {
    return static_cast<int>(std::lower_bound(names.begin(), names.end(), a) - names.begin());
  };
  const int n = static_cast<int>(names.size());
  std::vector<int> labels, order;
  std::vector<std::string> sequence_of;
  for (const FrameMetadata& m : actions.meta) {
    labels.push_back(index_of(m.action));
    sequence_of.push_back(m.sequence);
    order.push_back(m.frame);
  }
  BaggingOptions bagging = options.bagging;
  bagging.threads = options.threads;
  POSECAST_ASSIGN_OR_RETURN(BaggedTrees classifier,
                            TrainBaggedTrees(actions.features, labels, n, bagging));
  // an action missing from the action database has no sequence: it gets no rate (its own class)
  std::vector<int> present(n, 0);
  for (int a : labels) present[a] = 1;
  std::vector<int> compact(n, -1), members;
  for (int a = 0; a < n; ++a)
    if (present[a]) compact[a] = static_cast<int>(members.size()), members.push_back(a);
  std::vector<int> compact_labels;
  for (int a : labels) compact_labels.push_back(compact[a]);
  POSECAST_ASSIGN_OR_RETURN(const Eigen::MatrixXd dtw_present,
                            ActionDtwMatrix(actions.features, compact_labels, sequence_of, order,
                                            static_cast<int>(members.size()), options.threads));
  // absent actions lie at the largest distance, above any threshold
  Eigen::MatrixXd dtw = Eigen::MatrixXd::Constant(n, n, dtw_present.maxCoeff() * 2 + 1);
  for (size_t i = 0; i < members.size(); ++i)
    for (size_t j = 0; j < members.size(); ++j) dtw(members[i], members[j]) = dtw_present(i, j);
  dtw.diagonal().setZero();
  Rng rng(options.seed);
  POSECAST_ASSIGN_OR_RETURN(ActionChain chain, ActionChain::FromDtw(dtw, options.rates, &rng));
  AmmDatabase db;
  db.features = poses.features;
  db.poses = poses.poses;
  for (const FrameMetadata& m : poses.meta) db.actions.push_back(index_of(m.action));
  return FromParts(std::move(names), std::move(db), std::move(classifier), std::move(chain),
                   options);
}

Eigen::MatrixXd ActionMixtureModel::BaseDistributions(
    const Eigen::Ref<const Eigen::VectorXd>& distances) const {
  const Eigen::Index m = distances.size();
  const int n = static_cast<int>(actions_.size());
  // Eq. (3.10)-(3.11): p^f_i(m) = w_m c_i(m) / S_i with w_m = 1 / (d_m + z), c_i(m) = 1 for a
  // key pose of action i and 1/N otherwise, S_i = T_i + (T - T_i) / N
  Eigen::VectorXd w = (distances.array() + options_.z).inverse();
  Eigen::VectorXd t_action = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < m; ++k) t_action(database_.actions[k]) += w(k);
  const double t = w.sum();
  Eigen::MatrixXd pf(m, n);
  for (int i = 0; i < n; ++i) {
    const double s = t_action(i) + (t - t_action(i)) / n;
    for (Eigen::Index k = 0; k < m; ++k)
      pf(k, i) = w(k) * (database_.actions[k] == i ? 1.0 : 1.0 / n) / s;
  }
  // Eq. (3.17): p^a_i(m) = pi_k(i) * sum_{j in I_k} p^f_j(m); Eq. (3.18)-(3.19)
  Eigen::MatrixXd class_sum = Eigen::MatrixXd::Zero(m, chain_.classes.size());
  for (int j = 0; j < n; ++j) class_sum.col(chain_.class_of[j]) += pf.col(j);
  Eigen::MatrixXd base(m, n);
  for (int i = 0; i < n; ++i) {
    base.col(i) =
        options_.u_f * pf.col(i) + options_.u_a * chain_.pi(i) * class_sum.col(chain_.class_of[i]);
    double z = 0;
    for (Eigen::Index k = 0; k < m; ++k)
      if (database_.actions[k] == i) z += base(k, i);
    // an action without key poses has no base distribution: it is left out of the mixture
    base.col(i) = z > 0 ? Eigen::VectorXd(base.col(i) / z) : Eigen::VectorXd::Zero(m);
  }
  return base;
}

StatusOr<AmmEstimate> ActionMixtureModel::Estimate(
    const Eigen::Ref<const Eigen::VectorXf>& feature) const {
  return Estimate(feature, options_.top_actions);
}

StatusOr<AmmEstimate> ActionMixtureModel::Estimate(const Eigen::Ref<const Eigen::VectorXf>& feature,
                                                   int top_actions) const {
  POSECAST_ASSIGN_OR_RETURN(std::vector<AmmEstimate> e,
                            Estimate(feature, std::vector<int>{top_actions}));
  return std::move(e[0]);
}

StatusOr<std::vector<AmmEstimate>> ActionMixtureModel::Estimate(
    const Eigen::Ref<const Eigen::VectorXf>& feature, const std::vector<int>& top_actions) const {
  if (feature.size() != database_.features.cols())
    return InvalidArgumentError("AMM: a feature of " + std::to_string(feature.size()) +
                                " values, the model's have " +
                                std::to_string(database_.features.cols()));
  if (!feature.allFinite()) return InvalidArgumentError("AMM: the feature is not finite");
  const Eigen::VectorXf dots = database_.features * feature;
  const double fn = feature.squaredNorm();
  Eigen::VectorXd d(dots.size());
  for (Eigen::Index k = 0; k < d.size(); ++k)
    d(k) = std::sqrt(std::max(0.0, fn + squared_norms_(k) - 2.0 * dots(k)));
  // the votes and the base distributions once; the mixture per N_a
  const Eigen::VectorXd votes = classifier_.Votes(feature.data());
  const Eigen::MatrixXd base = BaseDistributions(d);
  const int n = static_cast<int>(actions_.size());
  // the N_a most likely actions (ties to the lower action)
  std::vector<int> ranked(n);
  std::iota(ranked.begin(), ranked.end(), 0);
  std::stable_sort(ranked.begin(), ranked.end(), [&](int a, int b) { return votes(a) > votes(b); });
  std::vector<AmmEstimate> out;
  for (const int top_n : top_actions) {
    AmmEstimate e;
    e.action_votes = votes;
    const int top = top_n > 0 ? std::min(top_n, n) : n;
    e.posterior = Eigen::VectorXd::Zero(d.size());
    for (int r = 0; r < top; ++r) e.posterior += votes(ranked[r]) * base.col(ranked[r]);
    // no vote for any action in the mixture (a classifier without trees): every action equally
    if (!(e.posterior.sum() > 0)) e.posterior = base.rowwise().sum();
    const double total = e.posterior.sum();
    if (total > 0) e.posterior /= total;
    Eigen::Index best = 0;
    for (Eigen::Index k = 1; k < e.posterior.size(); ++k)
      if (e.posterior(k) > e.posterior(best)) best = k;
    e.key_pose = static_cast<int>(best);
    e.pose = database_.poses[best];
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace posecast

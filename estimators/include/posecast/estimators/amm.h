// The action-mixture model (dissertation Sec. 3.2, Eq. 3.4-3.5 and 3.10-3.19): the pose of a
// feature x is the human-pose database's key pose of largest
//   p(y' | x) ~ sum over the N_a most likely actions a of g_a(x) p(y' | a, x)
// where g_a is the bagged CART vote (cart.h) and the base distribution p(y' | a, x) combines the
// estimation step (inverse feature distance, 1/N for a pose of another action, Eq. 3.10-3.11)
// with the redistribution step (the action chain's stationary weights, action_chain.h,
// Eq. 3.17), Eq. (3.18)-(3.19).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/action_chain.h"
#include "posecast/estimators/cart.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// The AMM's classifier by default: the bagged CART trees of Sec. 3.2.1, each split searching a
/// random sqrt(D) of the dimensions (CartOptions::features_per_split = -1), posecast's choice
/// by measurement (the chapter-3 experiment's --amm-subspace 0 gives the dissertation's
/// all-dimension search).
inline BaggingOptions AmmBagging() {
  BaggingOptions b;
  b.cart.features_per_split = -1;
  return b;
}

struct AmmOptions {
  double z = 0.1;                         ///< Eq. (3.10)'s constant (the dissertation's 0.1)
  double u_f = 1.0, u_a = 1.0;            ///< Eq. (3.18)'s weights (the dissertation's 1 and 1)
  int top_actions = 0;                    ///< N_a of Sec. 3.4.2: actions in the mixture, 0 = all
  BaggingOptions bagging = AmmBagging();  ///< the action classifier
  ActionRateOptions rates;                ///< Eq. (3.14)
  uint64_t seed = 2016;                   ///< r of Eq. (3.14)
  int threads = 0;                        ///< training; 0 = DefaultThreadCount()
};

/// The human-pose database D: key poses with their features and action indices.
struct AmmDatabase {
  FeatureMatrix features;  ///< M x D
  std::vector<Pose15> poses;
  std::vector<int> actions;  ///< per key pose, in [0, N)
};

struct AmmEstimate {
  int key_pose = -1;             ///< index into the database (Eq. 3.4's arg max)
  Pose15 pose{};                 ///< its pose
  Eigen::VectorXd action_votes;  ///< g_a(x), N values summing to 1
  Eigen::VectorXd posterior;     ///< p(y' | x) over the M key poses, summing to 1
};

class ActionMixtureModel {
 public:
  /// From its parts; `actions` names the N actions (the classifier's and the chain's states).
  static StatusOr<ActionMixtureModel> FromParts(std::vector<std::string> actions,
                                                AmmDatabase database, BaggedTrees classifier,
                                                ActionChain chain, const AmmOptions& options);

  /// Trains on the human-pose database `poses` (its key poses) and the action database
  /// `actions` (the classifier's rows and the DTW sequences: its frames grouped by
  /// meta.sequence in meta.frame order). Both need meta with action labels; the actions are
  /// the sorted names seen in either.
  static StatusOr<ActionMixtureModel> Train(const TrainingSet& poses, const TrainingSet& actions,
                                            const AmmOptions& options = {});

  /// The estimate for one feature of the database's dimension.
  StatusOr<AmmEstimate> Estimate(const Eigen::Ref<const Eigen::VectorXf>& feature) const;
  /// The same with N_a = `top_actions` instead of options().top_actions (0 or less = all): the
  /// sweep of Sec. 3.4.2 on one trained model.
  StatusOr<AmmEstimate> Estimate(const Eigen::Ref<const Eigen::VectorXf>& feature,
                                 int top_actions) const;
  /// One estimate per N_a of `top_actions`, the distances, votes and base distributions
  /// computed once: the sweep of Sec. 3.4.2 at the cost of little more than one estimate.
  StatusOr<std::vector<AmmEstimate>> Estimate(const Eigen::Ref<const Eigen::VectorXf>& feature,
                                              const std::vector<int>& top_actions) const;

  /// The base distributions p(y' | a, x) (Eq. 3.19) given the feature distances to the M key
  /// poses: M x N, column a summing to 1 over the key poses of action a.
  Eigen::MatrixXd BaseDistributions(const Eigen::Ref<const Eigen::VectorXd>& distances) const;

  const std::vector<std::string>& actions() const { return actions_; }
  const AmmDatabase& database() const { return database_; }
  const BaggedTrees& classifier() const { return classifier_; }
  const ActionChain& chain() const { return chain_; }
  const AmmOptions& options() const { return options_; }

 private:
  std::vector<std::string> actions_;
  AmmDatabase database_;
  Eigen::VectorXf squared_norms_;  ///< |x'|^2 per key pose
  BaggedTrees classifier_;
  ActionChain chain_;
  AmmOptions options_;
};

/// The AMM's three databases (Sec. 3.4), drawn from the same frames.
struct AmmDatabases {
  TrainingSet poses, refinement, actions;
};

/// The rows of the three databases, each in increasing order (DrawAmmDatabases' draw).
struct AmmDatabaseRows {
  std::vector<int> poses, refinement, actions;
};
StatusOr<AmmDatabaseRows> DrawAmmDatabaseRows(std::vector<int> rows, size_t pose_count,
                                              size_t refinement_count, uint64_t seed);

/// `rows` of `set` shuffled with Rng::Stream(seed, 0x4D4D): the first `pose_count` form the
/// human-pose database, the next `refinement_count` the refinement database and the rest the
/// action database, each in increasing row order. Fails unless pose_count >= 1 and the action
/// database keeps at least one frame.
StatusOr<AmmDatabases> DrawAmmDatabases(const TrainingSet& set, std::vector<int> rows,
                                        size_t pose_count, size_t refinement_count, uint64_t seed);

/// The N x N matrix of normalised DTW distances between actions: DTW(i, j) is the mean over
/// every pair of a sequence of action i and one of action j (i != j) of NormalisedDtw on their
/// features. `actions[r]` is row r's action, `sequence_of[r]` its sequence and `order[r]` its
/// place in it.
StatusOr<Eigen::MatrixXd> ActionDtwMatrix(const Eigen::Ref<const FeatureMatrix>& features,
                                          const std::vector<int>& actions,
                                          const std::vector<std::string>& sequence_of,
                                          const std::vector<int>& order, int action_count,
                                          int threads = 0);

}  // namespace posecast

// The redistribution step of the action-mixture model (dissertation Sec. 3.2.2, Eq. 3.14-3.17):
// how similar the actions are (normalised dynamic time warping between action sequences of
// features), a continuous-time Markov chain over the actions whose arrival rates grow with that
// similarity, the chain's irreducible classes and each class's stationary distribution, and the
// weighting of the estimation step's per-action distributions by it.
//
// Written by hand: no Debian library offers a CTMC's class decomposition together with DTW; the
// linear algebra is Eigen's.
#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/rng.h"
#include "posecast/core/status.h"

namespace posecast {

/// The normalised DTW distance between two sequences of feature vectors (one frame per column,
/// the same row count): the least total Euclidean frame-to-frame cost over every monotone
/// alignment from (first, first) to (last, last) with steps (1, 0), (0, 1) and (1, 1), divided by
/// the number of frame pairs on that alignment. Fails on an empty sequence or differing
/// dimensions.
StatusOr<double> NormalisedDtw(const Eigen::Ref<const Eigen::MatrixXf>& a,
                               const Eigen::Ref<const Eigen::MatrixXf>& b);

/// The same from the frame-to-frame costs: cost(i, j) between frame i of one sequence and frame
/// j of the other (e.g. rows of a precomputed distance matrix). Fails on an empty or non-finite
/// cost matrix.
StatusOr<double> NormalisedDtwFromCosts(const Eigen::Ref<const Eigen::MatrixXd>& cost);

struct ActionRateOptions {
  double z1 = 1.0;  ///< Eq. (3.14)'s constant (the dissertation's 1)
  /// Eq. (3.14)'s threshold; NaN: the mean minus the standard deviation of the off-diagonal
  /// DTW values (the dissertation's choice, Sec. 3.4.1).
  double tau = std::numeric_limits<double>::quiet_NaN();
};

/// Eq. (3.14): lambda_ij = z1 / (DTW(i, j) + r) when DTW(i, j) < tau, else 0, r ~ U[0, 1) drawn
/// per ordered pair in row order from `rng`; the diagonal is 0. `dtw` is N x N (its diagonal is
/// ignored). Fails on a non-square matrix or a negative or non-finite off-diagonal value.
StatusOr<Eigen::MatrixXd> ActionRates(const Eigen::Ref<const Eigen::MatrixXd>& dtw,
                                      const ActionRateOptions& options, Rng* rng);

/// Eq. (3.16): the generator Q of the chain, Q(i, j) = lambda_ij off the diagonal and
/// Q(i, i) = -sum_{k != i} lambda_ik.
Eigen::MatrixXd ChainGenerator(const Eigen::Ref<const Eigen::MatrixXd>& rates);

/// The partition of the states into the fewest sets on each of which the chain is irreducible:
/// the strongly connected components of the graph i -> j for Q(i, j) > 0 (i != j). Each class
/// lists its states in increasing order; classes are ordered by their smallest state.
std::vector<std::vector<int>> IrreducibleClasses(const Eigen::Ref<const Eigen::MatrixXd>& q);

/// The stationary distribution pi_k of the chain restricted to `states` (Q_k: Q's rows and
/// columns of those states): the solution of pi_k Q_k = 0 with sum 1 when the class is closed
/// (no rate leaves it, so the finite irreducible chain is positive recurrent); uniform otherwise,
/// as the dissertation prescribes. `states` must be one of IrreducibleClasses(q).
Eigen::VectorXd ClassStationaryDistribution(const Eigen::Ref<const Eigen::MatrixXd>& q,
                                            const std::vector<int>& states);

/// The chain's classes with their stationary distributions, built once per model.
struct ActionChain {
  Eigen::MatrixXd q;                      ///< N x N generator
  std::vector<std::vector<int>> classes;  ///< IrreducibleClasses(q)
  std::vector<int> class_of;              ///< per state, its class index
  Eigen::VectorXd pi;                     ///< per state i, pi_k(i) of its class k

  /// From the N x N DTW matrix between actions (Eq. 3.14-3.16).
  static StatusOr<ActionChain> FromDtw(const Eigen::Ref<const Eigen::MatrixXd>& dtw,
                                       const ActionRateOptions& options, Rng* rng);
  /// From a generator directly.
  static ActionChain FromGenerator(const Eigen::Ref<const Eigen::MatrixXd>& q);

  /// Eq. (3.17): p^a_i = pi_k(i) * sum_{j in I_k} p^f_j for every state i of class k, applied
  /// to one value per action (e.g. the estimation step's probability of one database pose under
  /// each action). Fails when the size is not N.
  StatusOr<Eigen::VectorXd> Redistribute(const Eigen::Ref<const Eigen::VectorXd>& p_f) const;
};

}  // namespace posecast

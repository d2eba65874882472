// The reconstructed VISH of the dissertation's Sec. 4.4.2: a non-occluded feature x_n estimated
// from an occluded one x_o by the linear model x_r = W x_o + psi of Eq. (4.3), whose most
// probable value is x_r = W x_o (Eq. 4.4), the output of a two-layer linear network (Fig. 4.16).
//
// W is learned by ridge regression from training pairs (x_o, x_n), rows of two N x D matrices,
// with the means taken out (the offset is not penalised):
//   W = argmin sum_i ||x_n,i - mu_n - W (x_o,i - mu_o)||^2 + lambda ||W||_F^2
//     = Xn_c^T (Xo_c Xo_c^T + lambda I)^-1 Xo_c,
//   x_r = mu_n + W (x_o - mu_o) = mu_n + Xn_c^T alpha(x_o),
//   alpha(x_o) = (K + lambda I)^-1 Xo_c (x_o - mu_o),
// where Xo_c, Xn_c are the centred training rows and K = Xo_c Xo_c^T is their N x N Gram
// matrix. This dual (kernel) form never builds the D x D system (D = 4179 for the default VISH,
// N a few thousand frames).
//
// lambda is relative: the penalty used is lambda * trace(K) / N, i.e. lambda times the mean
// squared norm of a centred occluded row, so the same list of lambdas (DefaultLambdas(), 1e-4 ..
// 1e2) suits features of any scale. lambda -> 0 gives the least-squares map of least norm;
// large lambda shrinks x_r towards mu_n. When every occluded row is the same (trace(K) = 0) the
// penalty is lambda itself, and x_r = mu_n.
//
// The training pairs are typically the same frames' features twice, e.g. from the extractors
// "VISH:occlude_leaf=k" and "VISH" (feature.h), for one leaf k or a mixture of leaves.
//
// Computation, in double: K is reduced once to a tridiagonal T = Q^T K Q (Householder, the first
// step of an eigen-decomposition, without its iterations: Eigen's full SelfAdjointEigenSolver
// took 22 s at N = 2500 against 5 s for this step), and the training rows are rotated to
// Q^T Xo_c and Q^T Xn_c. (K + lambda I)^-1 then costs O(N) per right-hand side for any lambda
// (an LDL^T of T + lambda I), so one reduction serves the whole list, and a reconstruction costs
// two N x D products per row. Memory: two N x D double matrices, plus the N x N Gram matrix
// twice while fitting. Measured at N = 2500, D = 4179, 500 validation pairs, 7 lambdas, one
// thread on a loaded machine: Gram 3 s, reduction 5 s, rotation 10 s, validation 9 s (28 s in
// all); Reconstruct 4.5 ms per row. Every product runs over fixed blocks of rows and columns on
// one thread each (OpenMP's own splitting of Eigen's products is turned off inside), so the
// result is the same for any thread count.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// The linear reconstruction x_r = W x_o of Eq. (4.3)-(4.4), fitted by ridge regression with
/// the relative regulariser chosen on validation pairs (see the file comment).
class LinearReconstruction {
 public:
  /// 1e-4, 1e-3, ..., 1e2: relative lambdas by decades.
  static std::vector<double> DefaultLambdas();

  /// Fits on training pairs (rows of `occluded` / `clean`, N x D, any finite values; row i of
  /// one is the occluded feature of row i of the other) for each relative lambda in `lambdas`
  /// (each in [1e-10, 1e10]) and keeps the lambda of least mean squared error per value,
  /// sum (x_r - x_n)^2 / (M D), on the M validation pairs (`val_occluded` / `val_clean`,
  /// M x D); ties go to the first in the list. Errors name the argument: shapes that differ, no
  /// rows, a non-finite value (with its row and column), a lambda out of range. The blocks are
  /// split between up to `threads` threads (0 = DefaultThreadCount()), in Fit and Reconstruct.
  static StatusOr<LinearReconstruction> Fit(const Eigen::Ref<const FeatureMatrix>& occluded,
                                            const Eigen::Ref<const FeatureMatrix>& clean,
                                            const Eigen::Ref<const FeatureMatrix>& val_occluded,
                                            const Eigen::Ref<const FeatureMatrix>& val_clean,
                                            const std::vector<double>& lambdas, int threads = 0);

  /// x_r = mu_n + W (x_o - mu_o) for every row of `occluded` (M x D, M >= 0), M x D. Fails on
  /// another width or a non-finite value.
  StatusOr<FeatureMatrix> Reconstruct(const Eigen::Ref<const FeatureMatrix>& occluded) const;

  /// The chosen relative lambda.
  double lambda() const { return lambda_; }
  /// The penalty it stands for: lambda() * trace(K) / N (lambda() when trace(K) = 0).
  double absolute_lambda() const { return absolute_lambda_; }
  /// The relative lambdas tried, in the order given.
  std::vector<double> lambdas() const { return lambdas_; }
  /// The validation mean squared error per value of each lambda in lambdas().
  std::vector<double> validation_errors() const { return validation_errors_; }
  /// D.
  int dimension() const { return static_cast<int>(mean_occluded_.size()); }
  /// N.
  int training_size() const { return static_cast<int>(occluded_rotated_.rows()); }

 private:
  LinearReconstruction() = default;

  Eigen::VectorXd mean_occluded_, mean_clean_;        // mu_o, mu_n (D)
  Eigen::MatrixXd occluded_rotated_, clean_rotated_;  // Q^T Xo_c, Q^T Xn_c (N x D)
  Eigen::VectorXd diagonal_, subdiagonal_;            // T (N, N - 1)
  double trace_scale_ = 1;                            // trace(K) / N, 1 when it is 0
  double lambda_ = 0, absolute_lambda_ = 0;
  std::vector<double> lambdas_, validation_errors_;
  int threads_ = 0;
};

}  // namespace posecast

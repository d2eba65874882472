// A directed tree of vector-valued Gaussian factors, the form of the kinematic model (dissertation
// Sec. 3.3, Eq. 3.22-3.26): each node s has p(x_s | x_pa(s)) = N(A_s x_pa(s) + b_s, Sigma_s) and
// the root p(x_root) = N(b_root, Sigma_root). Fitted by maximum likelihood (Eq. 3.24: a least
// squares regression of each node on its parent) and queried for the most likely values of the
// non-evidential nodes given the evidential ones (Eq. 3.26) by Gaussian belief propagation: one
// pass from the leaves to the root in information form, one back. On a tree it is exact.
//
// With A_s = 0 a factor is the dissertation's N(mu_s, Sigma_s) of a part's orientation relative
// to its parent; the regression lets the mean follow the parent's value when the data say so.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"

namespace posecast {

class GaussianTree {
 public:
  struct Node {
    int parent = -1;             ///< -1 for a root (there may be several: a forest)
    Eigen::MatrixXd a;           ///< d x d_parent (empty for a root)
    Eigen::VectorXd b;           ///< d
    Eigen::MatrixXd covariance;  ///< d x d, positive definite
  };

  /// From explicit factors; parents must precede their children (parent < index). Fails on
  /// inconsistent sizes or a covariance that is not positive definite.
  static StatusOr<GaussianTree> FromNodes(std::vector<Node> nodes);

  /// Maximum likelihood from samples: samples[s] is n x d_s (row k: node s in sample k).
  /// `ridge` is added to each covariance's diagonal (and regularises the regression) so that
  /// it stays positive definite on degenerate data.
  static StatusOr<GaussianTree> Fit(const std::vector<int>& parents,
                                    const std::vector<Eigen::MatrixXd>& samples,
                                    double ridge = 1e-6);

  /// The most likely values of every node given `evidence` (a value for an evidential node,
  /// nullopt otherwise); evidential nodes keep their values. Fails on a wrong size.
  StatusOr<std::vector<Eigen::VectorXd>> MostLikely(
      const std::vector<std::optional<Eigen::VectorXd>>& evidence) const;

  /// log p(x) up to the normalising constant: -1/2 sum_s r_s^T Sigma_s^-1 r_s.
  double LogDensity(const std::vector<Eigen::VectorXd>& x) const;

  const std::vector<Node>& nodes() const { return nodes_; }

 private:
  std::vector<Node> nodes_;
  std::vector<Eigen::MatrixXd> precision_;  ///< Sigma_s^-1
  std::vector<std::vector<int>> children_;
};

}  // namespace posecast

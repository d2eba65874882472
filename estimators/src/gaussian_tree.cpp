#include "posecast/estimators/gaussian_tree.h"

#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace posecast {

StatusOr<GaussianTree> GaussianTree::FromNodes(std::vector<Node> nodes) {
  GaussianTree t;
  t.children_.resize(nodes.size());
  for (size_t s = 0; s < nodes.size(); ++s) {
    const Node& n = nodes[s];
    const std::string where = "Gaussian tree: node " + std::to_string(s);
    const Eigen::Index d = n.b.size();
    if (d == 0) return InvalidArgumentError(where + " has no dimensions");
    if (n.parent >= static_cast<int>(s))
      return InvalidArgumentError(where + ": its parent " + std::to_string(n.parent) +
                                  " must come before it");
    if (n.parent >= 0) {
      const Eigen::Index dp = nodes[n.parent].b.size();
      if (n.a.rows() != d || n.a.cols() != dp)
        return InvalidArgumentError(where + ": 'a' must be " + std::to_string(d) + " x " +
                                    std::to_string(dp));
      t.children_[n.parent].push_back(static_cast<int>(s));
    }
    if (n.covariance.rows() != d || n.covariance.cols() != d)
      return InvalidArgumentError(where + ": the covariance must be " + std::to_string(d) + " x " +
                                  std::to_string(d));
    const Eigen::LLT<Eigen::MatrixXd> llt(n.covariance);
    if (llt.info() != Eigen::Success || !n.covariance.allFinite())
      return InvalidArgumentError(where + ": the covariance is not positive definite");
    t.precision_.push_back(llt.solve(Eigen::MatrixXd::Identity(d, d)));
  }
  t.nodes_ = std::move(nodes);
  return t;
}

StatusOr<GaussianTree> GaussianTree::Fit(const std::vector<int>& parents,
                                         const std::vector<Eigen::MatrixXd>& samples,
                                         double ridge) {
  if (parents.size() != samples.size() || samples.empty())
    return InvalidArgumentError("Gaussian tree: one sample matrix per node expected");
  const Eigen::Index n = samples[0].rows();
  if (n < 2) return InvalidArgumentError("Gaussian tree: at least 2 samples are needed");
  std::vector<Node> nodes(parents.size());
  for (size_t s = 0; s < parents.size(); ++s) {
    const Eigen::MatrixXd& y = samples[s];
    if (y.rows() != n)
      return InvalidArgumentError("Gaussian tree: node " + std::to_string(s) + " has " +
                                  std::to_string(y.rows()) + " samples, expected " +
                                  std::to_string(n));
    if (!y.allFinite())
      return InvalidArgumentError("Gaussian tree: a sample of node " + std::to_string(s) +
                                  " is not finite");
    Node& node = nodes[s];
    node.parent = parents[s];
    if (node.parent >= static_cast<int>(s))
      return InvalidArgumentError("Gaussian tree: node " + std::to_string(s) +
                                  "'s parent must come before it");
    Eigen::MatrixXd residual;
    if (node.parent < 0) {
      node.b = y.colwise().mean().transpose();
      residual = y.rowwise() - node.b.transpose();
    } else {
      // least squares of y on [x_parent, 1]: the maximum-likelihood mean of a linear Gaussian
      const Eigen::MatrixXd& x = samples[node.parent];
      Eigen::MatrixXd design(n, x.cols() + 1);
      design << x, Eigen::VectorXd::Ones(n);
      Eigen::MatrixXd gram = design.transpose() * design;
      gram.diagonal().array() += ridge * n;
      const Eigen::MatrixXd coef = gram.ldlt().solve(design.transpose() * y);  // (dp + 1) x d
      node.a = coef.topRows(x.cols()).transpose();
      node.b = coef.bottomRows(1).transpose();
      residual = y - design * coef;
    }
    node.covariance = residual.transpose() * residual / static_cast<double>(n);
    node.covariance.diagonal().array() += ridge;
  }
  return FromNodes(std::move(nodes));
}

StatusOr<std::vector<Eigen::VectorXd>> GaussianTree::MostLikely(
    const std::vector<std::optional<Eigen::VectorXd>>& evidence) const {
  const size_t count = nodes_.size();
  if (evidence.size() != count)
    return InvalidArgumentError("Gaussian tree: " + std::to_string(evidence.size()) +
                                " evidence entries for " + std::to_string(count) + " nodes");
  for (size_t s = 0; s < count; ++s)
    if (evidence[s] && evidence[s]->size() != nodes_[s].b.size())
      return InvalidArgumentError("Gaussian tree: the evidence of node " + std::to_string(s) +
                                  " has " + std::to_string(evidence[s]->size()) + " values");
  // upward: each free node's information (J, h) over its own value from its own factor (with
  // an evidential parent folded in) and its children's messages
  std::vector<Eigen::MatrixXd> j(count);
  std::vector<Eigen::VectorXd> h(count);
  for (size_t s = 0; s < count; ++s) {
    const Node& n = nodes_[s];
    const Eigen::MatrixXd& p = precision_[s];
    j[s] = p;
    h[s] = p * n.b;
    if (n.parent >= 0 && evidence[n.parent]) h[s] += p * n.a * *evidence[n.parent];
  }
  for (size_t q = count; q-- > 0;) {
    const Node& n = nodes_[q];
    if (n.parent < 0 || evidence[n.parent]) continue;  // no message to send
    const Eigen::MatrixXd& p = precision_[q];
    const Eigen::MatrixXd pa = p * n.a;  // -J_sp
    if (evidence[q]) {
      // the factor at a known x_s, as a function of the parent: A^T P (x_s - b)
      j[n.parent] += n.a.transpose() * pa;
      h[n.parent] += pa.transpose() * (*evidence[q] - n.b);
    } else {
      // x_s maximised out: J_msg = A^T P A - A^T P J_s^-1 P A, h_msg = -A^T P b + A^T P J_s^-1 h_s
      const Eigen::LDLT<Eigen::MatrixXd> js(j[q]);
      j[n.parent] += n.a.transpose() * pa - pa.transpose() * js.solve(pa);
      h[n.parent] += -pa.transpose() * n.b + pa.transpose() * js.solve(h[q]);
    }
  }
  // downward: a root from its information, each child given its parent's value
  std::vector<Eigen::VectorXd> x(count);
  for (size_t s = 0; s < count; ++s) {
    if (evidence[s]) {
      x[s] = *evidence[s];
      continue;
    }
    const Node& n = nodes_[s];
    Eigen::VectorXd rhs = h[s];
    if (n.parent >= 0 && !evidence[n.parent]) rhs += precision_[s] * n.a * x[n.parent];
    x[s] = j[s].ldlt().solve(rhs);
  }
  return x;
}

double GaussianTree::LogDensity(const std::vector<Eigen::VectorXd>& x) const {
  double sum = 0;
  for (size_t s = 0; s < nodes_.size(); ++s) {
    const Node& n = nodes_[s];
    Eigen::VectorXd r = x[s] - n.b;
    if (n.parent >= 0) r -= n.a * x[n.parent];
    sum -= 0.5 * r.dot(precision_[s] * r);
  }
  return sum;
}

}  // namespace posecast

#include "posecast/estimators/action_chain.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <Eigen/LU>

namespace posecast {

StatusOr<double> NormalisedDtwFromCosts(const Eigen::Ref<const Eigen::MatrixXd>& costs) {
  const Eigen::Index n = costs.rows(), m = costs.cols();
  if (n == 0 || m == 0) return InvalidArgumentError("DTW: a sequence has no frames");
  if (!costs.allFinite()) return InvalidArgumentError("DTW: a frame-to-frame cost is not finite");
  // row i of the table: the least cost of aligning a[0..i] with b[0..j] and, beside it, the
  // number of pairs on that alignment (ties in cost go to the shorter alignment)
  std::vector<double> cost(static_cast<size_t>(m)), prev(static_cast<size_t>(m));
  std::vector<int> len(static_cast<size_t>(m)), prev_len(static_cast<size_t>(m));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      double best = 0;
      int best_len = 0;
      if (i > 0 || j > 0) {
        best = std::numeric_limits<double>::infinity();
        auto consider = [&](double c, int l) {
          if (c < best || (c == best && l < best_len)) best = c, best_len = l;
        };
        if (i > 0 && j > 0) consider(prev[j - 1], prev_len[j - 1]);
        if (i > 0) consider(prev[j], prev_len[j]);
        if (j > 0) consider(cost[j - 1], len[j - 1]);
      }
      cost[j] = best + costs(i, j);
      len[j] = best_len + 1;
    }
    std::swap(cost, prev);
    std::swap(len, prev_len);
  }
  return prev[m - 1] / prev_len[m - 1];
}

StatusOr<double> NormalisedDtw(const Eigen::Ref<const Eigen::MatrixXf>& a,
                               const Eigen::Ref<const Eigen::MatrixXf>& b) {
  if (a.cols() == 0 || b.cols() == 0) return InvalidArgumentError("DTW: a sequence has no frames");
  if (a.rows() != b.rows())
    return InvalidArgumentError("DTW: frames of " + std::to_string(a.rows()) + " and " +
                                std::to_string(b.rows()) + " dimensions");
  Eigen::MatrixXd costs(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.cols(); ++i)
    for (Eigen::Index j = 0; j < b.cols(); ++j)
      costs(i, j) = (a.col(i) - b.col(j)).cast<double>().norm();
  return NormalisedDtwFromCosts(costs);
}

StatusOr<Eigen::MatrixXd> ActionRates(const Eigen::Ref<const Eigen::MatrixXd>& dtw,
                                      const ActionRateOptions& options, Rng* rng) {
  const Eigen::Index n = dtw.rows();
  if (dtw.cols() != n)
    return InvalidArgumentError("action rates: the DTW matrix is " + std::to_string(n) + " x " +
                                std::to_string(dtw.cols()) + ", expected square");
  double sum = 0, sum2 = 0;
  int count = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) continue;
      const double v = dtw(i, j);
      if (!std::isfinite(v) || v < 0)
        return InvalidArgumentError("action rates: DTW(" + std::to_string(i) + ", " +
                                    std::to_string(j) + ") = " + std::to_string(v) +
                                    ", expected a finite value >= 0");
      sum += v, sum2 += v * v, ++count;
    }
  double tau = options.tau;
  if (std::isnan(tau)) {
    const double mean = count ? sum / count : 0.0;
    const double var = count ? std::max(0.0, sum2 / count - mean * mean) : 0.0;
    tau = mean - std::sqrt(var);
  }
  Eigen::MatrixXd rates = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) continue;
      const double r = rng->Uniform();  // drawn for every pair: the stream does not depend on tau
      if (dtw(i, j) < tau) rates(i, j) = options.z1 / (dtw(i, j) + r);
    }
  return rates;
}

Eigen::MatrixXd ChainGenerator(const Eigen::Ref<const Eigen::MatrixXd>& rates) {
  Eigen::MatrixXd q = rates;
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    q(i, i) = 0;
    q(i, i) = -q.row(i).sum();
  }
  return q;
}

std::vector<std::vector<int>> IrreducibleClasses(const Eigen::Ref<const Eigen::MatrixXd>& q) {
  // Tarjan's strongly connected components, iteratively over an explicit stack
  const int n = static_cast<int>(q.rows());
  std::vector<int> index(n, -1), low(n, 0), stack;
  std::vector<char> on_stack(n, 0);
  std::vector<std::vector<int>> classes;
  int next_index = 0;
  struct Frame {
    int v, next;
  };
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
    std::vector<Frame> calls = {{root, 0}};
    index[root] = low[root] = next_index++;
    stack.push_back(root);
    on_stack[root] = 1;
    while (!calls.empty()) {
      Frame& f = calls.back();
      if (f.next < n) {
        const int w = f.next++;
        if (w == f.v || !(q(f.v, w) > 0)) continue;
        if (index[w] < 0) {
          index[w] = low[w] = next_index++;
          stack.push_back(w);
          on_stack[w] = 1;
          calls.push_back({w, 0});
        } else if (on_stack[w]) {
          low[f.v] = std::min(low[f.v], index[w]);
        }
        continue;
      }
      const int v = f.v;
      calls.pop_back();
      if (!calls.empty()) low[calls.back().v] = std::min(low[calls.back().v], low[v]);
      if (low[v] != index[v]) continue;
      std::vector<int> c;
      for (int w = -1; w != v;) {
        w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        c.push_back(w);
      }
      std::sort(c.begin(), c.end());
      classes.push_back(std::move(c));
    }
  }
  std::sort(classes.begin(), classes.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a[0] < b[0]; });
  return classes;
}

Eigen::VectorXd ClassStationaryDistribution(const Eigen::Ref<const Eigen::MatrixXd>& q,
                                            const std::vector<int>& states) {
  const Eigen::Index m = static_cast<Eigen::Index>(states.size());
  const Eigen::VectorXd uniform = Eigen::VectorXd::Constant(m, 1.0 / std::max<Eigen::Index>(1, m));
  if (m <= 1) return uniform;
  Eigen::MatrixXd qk(m, m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b) qk(a, b) = q(states[a], states[b]);
  // a rate out of the class: the restricted chain loses mass and is not positive recurrent
  const double scale = std::max(1e-300, qk.cwiseAbs().maxCoeff());
  for (Eigen::Index a = 0; a < m; ++a)
    if (std::abs(qk.row(a).sum()) > 1e-12 * scale * m) return uniform;
  // pi Q_k = 0 with sum(pi) = 1: Q_k^T pi = 0 with its last equation replaced by the sum
  Eigen::MatrixXd a = qk.transpose();
  a.row(m - 1).setOnes();
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
  rhs(m - 1) = 1;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible()) return uniform;
  Eigen::VectorXd pi = lu.solve(rhs);
  // an irreducible finite chain's pi is positive; clamp rounding and renormalise
  pi = pi.cwiseMax(0.0);
  const double total = pi.sum();
  return total > 0 ? Eigen::VectorXd(pi / total) : uniform;
}

ActionChain ActionChain::FromGenerator(const Eigen::Ref<const Eigen::MatrixXd>& q) {
  ActionChain chain;
  chain.q = q;
  chain.classes = IrreducibleClasses(q);
  chain.class_of.assign(static_cast<size_t>(q.rows()), 0);
  chain.pi = Eigen::VectorXd::Zero(q.rows());
  for (size_t k = 0; k < chain.classes.size(); ++k) {
    const Eigen::VectorXd pk = ClassStationaryDistribution(q, chain.classes[k]);
    for (size_t a = 0; a < chain.classes[k].size(); ++a) {
      chain.class_of[chain.classes[k][a]] = static_cast<int>(k);
      chain.pi(chain.classes[k][a]) = pk(static_cast<Eigen::Index>(a));
    }
  }
  return chain;
}

StatusOr<ActionChain> ActionChain::FromDtw(const Eigen::Ref<const Eigen::MatrixXd>& dtw,
                                           const ActionRateOptions& options, Rng* rng) {
  POSECAST_ASSIGN_OR_RETURN(const Eigen::MatrixXd rates, ActionRates(dtw, options, rng));
  return FromGenerator(ChainGenerator(rates));
}

StatusOr<Eigen::VectorXd> ActionChain::Redistribute(
    const Eigen::Ref<const Eigen::VectorXd>& p_f) const {
  if (p_f.size() != q.rows())
    return InvalidArgumentError("redistribution: " + std::to_string(p_f.size()) +
                                " values, expected one per action (" + std::to_string(q.rows()) +
                                ")");
  std::vector<double> class_sum(classes.size(), 0.0);
  for (Eigen::Index i = 0; i < p_f.size(); ++i) class_sum[class_of[i]] += p_f(i);
  Eigen::VectorXd p_a(p_f.size());
  for (Eigen::Index i = 0; i < p_f.size(); ++i) p_a(i) = pi(i) * class_sum[class_of[i]];
  return p_a;
}

}  // namespace posecast

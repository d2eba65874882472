#include "posecast/estimators/gaussian_tree.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

Eigen::MatrixXd RandomMatrix(Eigen::Index r, Eigen::Index c, Rng* rng) {
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = rng->Normal();
  return m;
}

GaussianTree RandomTree(int count, Rng* rng) {
  std::vector<GaussianTree::Node> nodes(count);
  for (int s = 0; s < count; ++s) {
    const int d = 1 + static_cast<int>(rng->UniformInt(4));
    GaussianTree::Node& n = nodes[s];
    n.parent = s == 0 ? -1 : static_cast<int>(rng->UniformInt(s));
    if (s > 0 && rng->Uniform() < 0.15) n.parent = -1;  // now and then a second root
    if (n.parent >= 0) n.a = 0.7 * RandomMatrix(d, nodes[n.parent].b.size(), rng);
    n.b = RandomMatrix(d, 1, rng);
    const Eigen::MatrixXd l = RandomMatrix(d, d, rng);
    n.covariance = l * l.transpose() + 0.3 * Eigen::MatrixXd::Identity(d, d);
  }
  auto t = GaussianTree::FromNodes(nodes);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return *t;
}

// the most likely free values by assembling the whole quadratic and solving it at once
std::vector<Eigen::VectorXd> BruteForce(const GaussianTree& t,
                                        const std::vector<std::optional<Eigen::VectorXd>>& ev) {
  const auto& nodes = t.nodes();
  std::vector<Eigen::Index> offset(nodes.size(), -1);
  Eigen::Index dims = 0;
  for (size_t s = 0; s < nodes.size(); ++s)
    if (!ev[s]) offset[s] = dims, dims += nodes[s].b.size();
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(dims, dims);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(dims);
  for (size_t s = 0; s < nodes.size(); ++s) {
    // residual r = x_s - A x_p - b = S z + c, with z the free values stacked
    const auto& n = nodes[s];
    const Eigen::Index d = n.b.size();
    Eigen::MatrixXd sel = Eigen::MatrixXd::Zero(d, dims);
    Eigen::VectorXd c = -n.b;
    if (ev[s])
      c += *ev[s];
    else
      sel.block(0, offset[s], d, d) = Eigen::MatrixXd::Identity(d, d);
    if (n.parent >= 0) {
      if (ev[n.parent])
        c -= n.a * *ev[n.parent];
      else
        sel.block(0, offset[n.parent], d, n.a.cols()) -= n.a;
    }
    const Eigen::MatrixXd p = n.covariance.inverse();
    j += sel.transpose() * p * sel;
    h -= sel.transpose() * p * c;
  }
  const Eigen::VectorXd z = j.ldlt().solve(h);
  std::vector<Eigen::VectorXd> x(nodes.size());
  for (size_t s = 0; s < nodes.size(); ++s)
    x[s] = ev[s] ? *ev[s] : Eigen::VectorXd(z.segment(offset[s], nodes[s].b.size()));
  return x;
}

TEST(GaussianTree, BeliefPropagationMatchesBruteForceMaximisation) {
  Rng rng(8);
  for (int trial = 0; trial < 30; ++trial) {
    const GaussianTree t = RandomTree(2 + static_cast<int>(rng.UniformInt(10)), &rng);
    std::vector<std::optional<Eigen::VectorXd>> ev(t.nodes().size());
    for (size_t s = 0; s < ev.size(); ++s)
      if (rng.Uniform() < 0.4) ev[s] = RandomMatrix(t.nodes()[s].b.size(), 1, &rng);
    auto bp = t.MostLikely(ev);
    ASSERT_TRUE(bp.ok()) << bp.status().ToString();
    const auto brute = BruteForce(t, ev);
    for (size_t s = 0; s < ev.size(); ++s)
      EXPECT_LT(((*bp)[s] - brute[s]).norm(), 1e-8) << "trial " << trial << " node " << s;
    // and no nearby free configuration is more likely
    const double best = t.LogDensity(*bp);
    for (int k = 0; k < 5; ++k) {
      std::vector<Eigen::VectorXd> x = *bp;
      for (size_t s = 0; s < x.size(); ++s)
        if (!ev[s]) x[s] += 1e-3 * RandomMatrix(x[s].size(), 1, &rng);
      EXPECT_LE(t.LogDensity(x), best + 1e-12);
    }
  }
}

TEST(GaussianTree, NoEvidenceGivesTheMeansAlongTheTree) {
  // x0 ~ N(1, 1), x1 | x0 ~ N(2 x0 + 1, 1): the mode is x0 = 1, x1 = 3
  std::vector<GaussianTree::Node> nodes(2);
  nodes[0].b = Eigen::VectorXd::Constant(1, 1.0);
  nodes[0].covariance = Eigen::MatrixXd::Identity(1, 1);
  nodes[1].parent = 0;
  nodes[1].a = Eigen::MatrixXd::Constant(1, 1, 2.0);
  nodes[1].b = Eigen::VectorXd::Constant(1, 1.0);
  nodes[1].covariance = Eigen::MatrixXd::Identity(1, 1);
  auto t = GaussianTree::FromNodes(nodes);
  ASSERT_TRUE(t.ok());
  auto x = t->MostLikely({std::nullopt, std::nullopt});
  ASSERT_TRUE(x.ok());
  EXPECT_NEAR((*x)[0](0), 1.0, 1e-12);
  EXPECT_NEAR((*x)[1](0), 3.0, 1e-12);
  // x1 = 7 observed: maximise -(x0 - 1)^2 / 2 - (7 - 2 x0 - 1)^2 / 2 -> x0 = 13 / 5
  x = t->MostLikely({std::nullopt, Eigen::VectorXd::Constant(1, 7.0)});
  ASSERT_TRUE(x.ok());
  EXPECT_NEAR((*x)[0](0), 13.0 / 5, 1e-12);
}

TEST(GaussianTree, FitRecoversTheFactorsFromSamples) {
  Rng rng(12);
  const GaussianTree truth = RandomTree(5, &rng);
  const int n = 20000;
  std::vector<Eigen::MatrixXd> samples;
  std::vector<int> parents;
  for (const auto& node : truth.nodes()) {
    samples.emplace_back(n, node.b.size());
    parents.push_back(node.parent);
  }
  for (int k = 0; k < n; ++k)
    for (size_t s = 0; s < truth.nodes().size(); ++s) {
      const auto& node = truth.nodes()[s];
      Eigen::VectorXd mean = node.b;
      if (node.parent >= 0) mean += node.a * samples[node.parent].row(k).transpose();
      const Eigen::MatrixXd l = node.covariance.llt().matrixL();
      samples[s].row(k) = (mean + l * RandomMatrix(node.b.size(), 1, &rng)).transpose();
    }
  auto fit = GaussianTree::Fit(parents, samples);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  for (size_t s = 0; s < parents.size(); ++s) {
    const auto& a = truth.nodes()[s];
    const auto& b = fit->nodes()[s];
    EXPECT_LT((a.b - b.b).norm(), 0.1) << s;
    EXPECT_LT((a.covariance - b.covariance).norm(), 0.15 * a.covariance.norm()) << s;
    if (a.parent >= 0) EXPECT_LT((a.a - b.a).norm(), 0.05) << s;
  }
}

TEST(GaussianTree, RejectsBadFactorsAndEvidence) {
  std::vector<GaussianTree::Node> nodes(1);
  nodes[0].b = Eigen::VectorXd::Zero(2);
  nodes[0].covariance = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_FALSE(GaussianTree::FromNodes(nodes).ok());
  nodes[0].covariance = Eigen::MatrixXd::Identity(2, 2);
  auto t = GaussianTree::FromNodes(nodes);
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(t->MostLikely({Eigen::VectorXd::Zero(3)}).ok());
  EXPECT_FALSE(t->MostLikely({}).ok());
  nodes.push_back(nodes[0]);
  nodes[1].parent = 1;
  EXPECT_FALSE(GaussianTree::FromNodes(nodes).ok());
}

}  // namespace
}  // namespace posecast

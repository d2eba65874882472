#include "posecast/estimators/action_chain.h"

#include <gtest/gtest.h>

#include <cmath>

namespace posecast {
namespace {

Eigen::MatrixXf Sequence1D(std::initializer_list<float> values) {
  Eigen::MatrixXf s(1, static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (float v : values) s(0, i++) = v;
  return s;
}

TEST(NormalisedDtw, HandWorkedAlignment) {
  // |a_i - b_j| for a = (0, 1, 2), b = (0, 2):  0 2 / 1 1 / 2 0. The cheapest alignments,
  // (0,0)(1,0)(2,1) and (0,0)(1,1)(2,1), cost 0 + 1 + 0 over 3 pairs.
  auto d = NormalisedDtw(Sequence1D({0, 1, 2}), Sequence1D({0, 2}));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_DOUBLE_EQ(*d, 1.0 / 3.0);
  // symmetric
  EXPECT_DOUBLE_EQ(*NormalisedDtw(Sequence1D({0, 2}), Sequence1D({0, 1, 2})), 1.0 / 3.0);
}

TEST(NormalisedDtw, TimeStretchedCopiesAreZeroApart) {
  EXPECT_DOUBLE_EQ(*NormalisedDtw(Sequence1D({0, 0, 1, 1, 3}), Sequence1D({0, 1, 3})), 0.0);
}

TEST(NormalisedDtw, EuclideanFrameCost) {
  Eigen::MatrixXf a(2, 2), b(2, 1);
  a << 0, 3, 0, 4;  // frames (0, 0) and (3, 4)
  b << 3, 4;        // frame (3, 4)
  // the only alignment pairs both frames of a with b's one: (5 + 0) / 2
  EXPECT_DOUBLE_EQ(*NormalisedDtw(a, b), 2.5);
}

TEST(NormalisedDtw, RejectsBadInput) {
  EXPECT_FALSE(NormalisedDtw(Eigen::MatrixXf(1, 0), Sequence1D({1})).ok());
  EXPECT_FALSE(NormalisedDtw(Eigen::MatrixXf::Zero(2, 3), Eigen::MatrixXf::Zero(3, 3)).ok());
  Eigen::MatrixXf nan = Sequence1D({0, 1});
  nan(0, 1) = std::nanf("");
  EXPECT_FALSE(NormalisedDtw(nan, Sequence1D({0})).ok());
}

TEST(ActionRates, FollowsEquation314) {
  Eigen::MatrixXd dtw(3, 3);
  dtw << 0, 1, 5, 1, 0, 2, 5, 2, 0;
  ActionRateOptions o;
  o.z1 = 2.0;
  o.tau = 3.0;
  Rng rng(11), expected_rng(11);
  auto rates = ActionRates(dtw, o, &rng);
  ASSERT_TRUE(rates.ok()) << rates.status().ToString();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j) {
        EXPECT_EQ((*rates)(i, j), 0.0);
        continue;
      }
      const double r = expected_rng.Uniform();
      EXPECT_DOUBLE_EQ((*rates)(i, j), dtw(i, j) < 3.0 ? 2.0 / (dtw(i, j) + r) : 0.0);
    }
}

TEST(ActionRates, DefaultThresholdIsMeanMinusStd) {
  // off-diagonal values 1, 1, 2, 2, 6, 6: mean 3, std sqrt(14/3) = 2.16, tau = 0.84: no rate
  Eigen::MatrixXd dtw(3, 3);
  dtw << 0, 1, 6, 1, 0, 2, 6, 2, 0;
  Rng rng(1);
  auto rates = ActionRates(dtw, {}, &rng);
  ASSERT_TRUE(rates.ok());
  EXPECT_EQ(rates->cwiseAbs().maxCoeff(), 0.0);
  // values 0.5 (twice) and 4 (four times): mean 2.83, std 1.65, tau 1.18: only the 0.5 pairs
  dtw << 0, 0.5, 4, 0.5, 0, 4, 4, 4, 0;
  rates = ActionRates(dtw, {}, &rng);
  ASSERT_TRUE(rates.ok());
  EXPECT_GT((*rates)(0, 1), 0.0);
  EXPECT_GT((*rates)(1, 0), 0.0);
  EXPECT_EQ((*rates)(0, 2), 0.0);
  EXPECT_EQ((*rates)(2, 1), 0.0);
}

TEST(ActionRates, RejectsBadMatrices) {
  Rng rng(1);
  EXPECT_FALSE(ActionRates(Eigen::MatrixXd::Zero(2, 3), {}, &rng).ok());
  Eigen::MatrixXd dtw = Eigen::MatrixXd::Zero(2, 2);
  dtw(0, 1) = -1;
  EXPECT_FALSE(ActionRates(dtw, {}, &rng).ok());
}

TEST(ChainGenerator, RowsSumToZero) {
  Eigen::MatrixXd rates(3, 3);
  rates << 0, 1, 2, 3, 0, 0, 0.5, 0.5, 0;
  const Eigen::MatrixXd q = ChainGenerator(rates);
  EXPECT_DOUBLE_EQ(q(0, 0), -3.0);
  EXPECT_DOUBLE_EQ(q(1, 0), 3.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(q.row(i).sum(), 0.0, 1e-15);
}

TEST(ClassStationaryDistribution, ThreeStateCycleClosedForm) {
  // 0 -> 1 at rate a, 1 -> 2 at b, 2 -> 0 at c: equal flows pi_0 a = pi_1 b = pi_2 c, so
  // pi is proportional to (1/a, 1/b, 1/c) = (4, 2, 1) / 7 for a = 1, b = 2, c = 4
  Eigen::MatrixXd rates = Eigen::MatrixXd::Zero(3, 3);
  rates(0, 1) = 1, rates(1, 2) = 2, rates(2, 0) = 4;
  const Eigen::MatrixXd q = ChainGenerator(rates);
  const Eigen::VectorXd pi = ClassStationaryDistribution(q, {0, 1, 2});
  EXPECT_NEAR(pi(0), 4.0 / 7, 1e-12);
  EXPECT_NEAR(pi(1), 2.0 / 7, 1e-12);
  EXPECT_NEAR(pi(2), 1.0 / 7, 1e-12);
  EXPECT_NEAR((pi.transpose() * q).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(ClassStationaryDistribution, BirthDeathClosedForm) {
  // detailed balance: pi_1 / pi_0 = 2 / 1, pi_2 / pi_1 = 3 / 6, so pi = (1, 2, 1) / 4
  Eigen::MatrixXd rates = Eigen::MatrixXd::Zero(3, 3);
  rates(0, 1) = 2, rates(1, 0) = 1, rates(1, 2) = 3, rates(2, 1) = 6;
  const Eigen::VectorXd pi = ClassStationaryDistribution(ChainGenerator(rates), {0, 1, 2});
  EXPECT_NEAR(pi(0), 0.25, 1e-12);
  EXPECT_NEAR(pi(1), 0.5, 1e-12);
  EXPECT_NEAR(pi(2), 0.25, 1e-12);
}

// 0 <-> 1 -> 2 <-> 3, and 4 on its own
Eigen::MatrixXd HandMadeGenerator() {
  Eigen::MatrixXd rates = Eigen::MatrixXd::Zero(5, 5);
  rates(0, 1) = 1, rates(1, 0) = 2, rates(1, 2) = 0.5, rates(2, 3) = 3, rates(3, 2) = 1;
  return ChainGenerator(rates);
}

TEST(IrreducibleClasses, HandMadeGenerator) {
  const auto classes = IrreducibleClasses(HandMadeGenerator());
  ASSERT_EQ(classes.size(), 3u);
  EXPECT_EQ(classes[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(classes[1], (std::vector<int>{2, 3}));
  EXPECT_EQ(classes[2], (std::vector<int>{4}));
}

TEST(IrreducibleClasses, AgainstReachabilityOnRandomChains) {
  // i and j share a class exactly when each reaches the other (transitive closure)
  Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + static_cast<int>(rng.UniformInt(9));
    Eigen::MatrixXd rates = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j && rng.Uniform() < 0.2) rates(i, j) = 1 + rng.Uniform();
    std::vector<std::vector<char>> reach(n, std::vector<char>(n, 0));
    for (int i = 0; i < n; ++i) {
      reach[i][i] = 1;
      for (int j = 0; j < n; ++j)
        if (rates(i, j) > 0) reach[i][j] = 1;
    }
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          if (reach[i][k] && reach[k][j]) reach[i][j] = 1;
    const auto classes = IrreducibleClasses(ChainGenerator(rates));
    std::vector<int> class_of(n, -1);
    for (size_t c = 0; c < classes.size(); ++c)
      for (int s : classes[c]) {
        EXPECT_EQ(class_of[s], -1) << "state " << s << " in two classes";
        class_of[s] = static_cast<int>(c);
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        EXPECT_EQ(class_of[i] == class_of[j], reach[i][j] && reach[j][i])
            << "trial " << trial << " states " << i << ", " << j;
  }
}

TEST(ActionChain, OpenClassesAreUniformAndRedistributionFollowsEquation317) {
  const ActionChain chain = ActionChain::FromGenerator(HandMadeGenerator());
  // {0, 1} loses mass to 2: uniform; {2, 3} is closed: 3 pi_2 = 1 pi_3, pi = (1/4, 3/4); {4}: 1
  EXPECT_DOUBLE_EQ(chain.pi(0), 0.5);
  EXPECT_DOUBLE_EQ(chain.pi(1), 0.5);
  EXPECT_NEAR(chain.pi(2), 0.25, 1e-12);
  EXPECT_NEAR(chain.pi(3), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(chain.pi(4), 1.0);
  Eigen::VectorXd p_f(5);
  p_f << 0.1, 0.2, 0.3, 0.4, 0.5;
  auto p_a = chain.Redistribute(p_f);
  ASSERT_TRUE(p_a.ok());
  EXPECT_NEAR((*p_a)(0), 0.5 * 0.3, 1e-12);
  EXPECT_NEAR((*p_a)(1), 0.5 * 0.3, 1e-12);
  EXPECT_NEAR((*p_a)(2), 0.25 * 0.7, 1e-12);
  EXPECT_NEAR((*p_a)(3), 0.75 * 0.7, 1e-12);
  EXPECT_NEAR((*p_a)(4), 0.5, 1e-12);
  EXPECT_FALSE(chain.Redistribute(Eigen::VectorXd::Zero(4)).ok());
}

TEST(ActionChain, FromDtwIsDeterministicForASeed) {
  Eigen::MatrixXd dtw(4, 4);
  dtw << 0, 0.2, 3, 3, 0.2, 0, 3, 3, 3, 3, 0, 0.3, 3, 3, 0.3, 0;
  Rng a(9), b(9);
  auto x = ActionChain::FromDtw(dtw, {}, &a);
  auto y = ActionChain::FromDtw(dtw, {}, &b);
  ASSERT_TRUE(x.ok() && y.ok());
  EXPECT_EQ(x->q, y->q);
  // two similar pairs, nothing between them: two closed classes, each with its own pi
  ASSERT_EQ(x->classes.size(), 2u);
  EXPECT_NEAR(x->pi(0) + x->pi(1), 1.0, 1e-12);
  EXPECT_NEAR(x->pi(2) + x->pi(3), 1.0, 1e-12);
}

}  // namespace
}  // namespace posecast

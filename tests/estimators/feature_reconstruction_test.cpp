#include "posecast/estimators/feature_reconstruction.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

namespace posecast {
namespace {

FeatureMatrix Gaussian(int rows, int cols, double sigma, double mean, std::mt19937* rng) {
  std::normal_distribution<double> normal(mean, sigma);
  FeatureMatrix x(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) x(i, j) = static_cast<float>(normal(*rng));
  return x;
}

// rows x_o A^T + b (+ noise), in double, rounded to float
FeatureMatrix Mapped(const FeatureMatrix& xo, const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                     double noise, std::mt19937* rng) {
  Eigen::MatrixXd x = xo.cast<double>() * a.transpose();
  x.rowwise() += b.transpose();
  std::normal_distribution<double> normal(0, noise);
  if (noise > 0)
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] += normal(*rng);
  return x.cast<float>();
}

double MaxAbs(const FeatureMatrix& a, const FeatureMatrix& b) {
  return (a.cast<double>() - b.cast<double>()).cwiseAbs().maxCoeff();
}

TEST(LinearReconstruction, RecoversAKnownLinearMapWithASmallLambda) {
  std::mt19937 rng(7);
  const int d = 20;
  const Eigen::MatrixXd a = Eigen::MatrixXd(Gaussian(d, d, 0.5, 0, &rng).cast<double>());
  const Eigen::VectorXd b = Gaussian(1, d, 2, 3, &rng).cast<double>().transpose();
  // more pairs than values: the map is determined everywhere
  const FeatureMatrix xo = Gaussian(120, d, 3, 5, &rng);
  const FeatureMatrix val = Gaussian(40, d, 3, 5, &rng);
  auto fit = LinearReconstruction::Fit(xo, Mapped(xo, a, b, 0, &rng), val,
                                       Mapped(val, a, b, 0, &rng), {1e-10});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->dimension(), d);
  EXPECT_EQ(fit->training_size(), 120);
  const FeatureMatrix test = Gaussian(50, d, 3, 5, &rng);
  const FeatureMatrix truth = Mapped(test, a, b, 0, &rng);
  auto xr = fit->Reconstruct(test);
  ASSERT_TRUE(xr.ok());
  const double scale = truth.cwiseAbs().maxCoeff();
  std::printf("N > D: max |x_r - A x_o - b| = %.3g of max |x| %.3g\n", MaxAbs(*xr, truth), scale);
  EXPECT_LT(MaxAbs(*xr, truth), 1e-5 * scale);
  EXPECT_LT(fit->validation_errors()[0], 1e-10 * scale * scale);

  // fewer pairs than values (the dual form's case): exact on the training rows' affine span
  const int wide = 60;
  const Eigen::MatrixXd aw = Gaussian(wide, wide, 0.3, 0, &rng).cast<double>();
  const Eigen::VectorXd bw = Gaussian(1, wide, 1, 0, &rng).cast<double>().transpose();
  const FeatureMatrix few = Gaussian(15, wide, 2, 1, &rng);
  // affine combinations (weights summing to 1) of the training rows
  const auto span = [&](int rows) {
    Eigen::MatrixXd w = Gaussian(rows, 15, 1, 0, &rng).cast<double>();
    for (int i = 0; i < rows; ++i) w(i, 0) += 1 - w.row(i).sum();
    return FeatureMatrix((w * few.cast<double>()).cast<float>());
  };
  const FeatureMatrix val_few = span(10), test_few = span(10);
  auto fit_few = LinearReconstruction::Fit(few, Mapped(few, aw, bw, 0, &rng), val_few,
                                           Mapped(val_few, aw, bw, 0, &rng), {1e-10});
  ASSERT_TRUE(fit_few.ok()) << fit_few.status().ToString();
  auto xr_few = fit_few->Reconstruct(test_few);
  ASSERT_TRUE(xr_few.ok());
  const FeatureMatrix truth_few = Mapped(test_few, aw, bw, 0, &rng);
  EXPECT_LT(MaxAbs(*xr_few, truth_few), 1e-4 * truth_few.cwiseAbs().maxCoeff());
}

// Ridge regression is the posterior mean of a linear map with a N(0, tau^2) prior on its
// entries and N(0, sigma^2) noise when the penalty is sigma^2 / tau^2. With unit-variance
// inputs the relative lambda is the penalty / (D (N - 1) / N), so sigma^2 is chosen to put the
// best lambda at 0.1; pure noise wants the largest lambda, no noise the smallest.
TEST(LinearReconstruction, ValidationPicksTheLambdaOfTheNoise) {
  const int d = 20, n = 40;
  const double bayes_penalty = 0.1 * d * (n - 1) / n;
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    const Eigen::MatrixXd a = Gaussian(d, d, 1, 0, &rng).cast<double>();
    const Eigen::VectorXd b = Eigen::VectorXd::Constant(d, 4);
    const FeatureMatrix xo = Gaussian(n, d, 1, 0, &rng), val = Gaussian(4000, d, 1, 0, &rng);
    const double sigma = std::sqrt(bayes_penalty);
    auto fit = LinearReconstruction::Fit(xo, Mapped(xo, a, b, sigma, &rng), val,
                                         Mapped(val, a, b, sigma, &rng),
                                         LinearReconstruction::DefaultLambdas());
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    const std::vector<double> e = fit->validation_errors();
    ASSERT_EQ(e.size(), 7u);
    std::printf("seed %u: errors", seed);
    for (double x : e) std::printf(" %.4f", x);
    std::printf(" -> lambda %g\n", fit->lambda());
    EXPECT_EQ(fit->lambda(), 0.1) << seed;
    EXPECT_EQ(fit->lambdas(), LinearReconstruction::DefaultLambdas());
    EXPECT_LT(e[3], 0.99 * e[2]) << seed;
    EXPECT_LT(e[3], 0.99 * e[4]) << seed;

    // clean features unrelated to the occluded ones: only their mean can be predicted
    auto noise = LinearReconstruction::Fit(xo, Gaussian(n, d, 1, 4, &rng), val,
                                           Gaussian(4000, d, 1, 4, &rng),
                                           LinearReconstruction::DefaultLambdas());
    ASSERT_TRUE(noise.ok());
    EXPECT_EQ(noise->lambda(), 100) << seed;
    // an exact relation: the least penalty
    auto exact =
        LinearReconstruction::Fit(xo, Mapped(xo, a, b, 0, &rng), val, Mapped(val, a, b, 0, &rng),
                                  LinearReconstruction::DefaultLambdas());
    ASSERT_TRUE(exact.ok());
    EXPECT_EQ(exact->lambda(), 1e-4) << seed;
  }
}

// The primal ridge solve, D x D in double, against the dual form.
TEST(LinearReconstruction, MatchesTheBruteForcePrimalSolve) {
  const int d = 20;
  for (int n : {30, 12}) {
    std::mt19937 rng(11 + n);
    const Eigen::MatrixXd a = Gaussian(d, d, 0.7, 0, &rng).cast<double>();
    const Eigen::VectorXd b = Gaussian(1, d, 1, 2, &rng).cast<double>().transpose();
    const FeatureMatrix xo = Gaussian(n, d, 2, 1, &rng), val = Gaussian(25, d, 2, 1, &rng);
    const FeatureMatrix xn = Mapped(xo, a, b, 0.5, &rng), val_n = Mapped(val, a, b, 0.5, &rng);
    const std::vector<double> lambdas = {1e-3, 0.1, 10};
    auto fit = LinearReconstruction::Fit(xo, xn, val, val_n, lambdas);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();

    const Eigen::MatrixXd o = xo.cast<double>(), c = xn.cast<double>();
    const Eigen::RowVectorXd mu_o = o.colwise().mean(), mu_n = c.colwise().mean();
    const Eigen::MatrixXd oc = o.rowwise() - mu_o, cc = c.rowwise() - mu_n;
    const double scale = oc.squaredNorm() / n;  // trace(K) / N
    const auto primal = [&](double lambda, const FeatureMatrix& q) {
      const Eigen::MatrixXd system =
          oc.transpose() * oc + lambda * scale * Eigen::MatrixXd::Identity(d, d);
      const Eigen::MatrixXd wt = system.ldlt().solve(oc.transpose() * cc);  // W^T
      Eigen::MatrixXd x = (q.cast<double>().rowwise() - mu_o) * wt;
      return Eigen::MatrixXd(x.rowwise() + mu_n);
    };
    for (size_t l = 0; l < lambdas.size(); ++l) {
      const double mse = (primal(lambdas[l], val) - val_n.cast<double>()).squaredNorm() /
                         (val.rows() * static_cast<double>(d));
      EXPECT_NEAR(fit->validation_errors()[l], mse, 1e-9 * mse) << n << " " << lambdas[l];
    }
    EXPECT_NEAR(fit->absolute_lambda(), fit->lambda() * scale, 1e-12 * fit->absolute_lambda());
    const FeatureMatrix test = Gaussian(30, d, 2, 1, &rng);
    auto xr = fit->Reconstruct(test);
    ASSERT_TRUE(xr.ok());
    const Eigen::MatrixXd expected = primal(fit->lambda(), test);
    const double diff = (xr->cast<double>() - expected).cwiseAbs().maxCoeff();
    std::printf("N = %d: lambda %g, max |dual - primal| = %.3g\n", n, fit->lambda(), diff);
    EXPECT_LT(diff, 1e-6 * std::max(1.0, expected.cwiseAbs().maxCoeff()));
  }
}

TEST(LinearReconstruction, SameBytesForAnyThreadCount) {
  // several blocks of rows (256) and of columns in every product
  std::mt19937 rng(3);
  const int n = 600, d = 300, m = 300;
  const FeatureMatrix xo = Gaussian(n, d, 1, 2, &rng), xn = Gaussian(n, d, 1, 0, &rng);
  const FeatureMatrix vo = Gaussian(m, d, 1, 2, &rng), vn = Gaussian(m, d, 1, 0, &rng);
  const FeatureMatrix test = Gaussian(m, d, 1, 2, &rng);
  auto one = LinearReconstruction::Fit(xo, xn, vo, vn, {1e-3, 1e-1, 10}, 1);
  ASSERT_TRUE(one.ok());
  auto x1 = one->Reconstruct(test);
  ASSERT_TRUE(x1.ok());
  for (int threads : {2, 3, 0}) {
    auto many = LinearReconstruction::Fit(xo, xn, vo, vn, {1e-3, 1e-1, 10}, threads);
    ASSERT_TRUE(many.ok());
    EXPECT_EQ(many->validation_errors(), one->validation_errors()) << threads;
    auto x = many->Reconstruct(test);
    ASSERT_TRUE(x.ok());
    EXPECT_EQ(*x, *x1) << threads;
  }
}

TEST(LinearReconstruction, ConstantOccludedRowsGiveTheCleanMean) {
  std::mt19937 rng(5);
  const FeatureMatrix xo = FeatureMatrix::Constant(10, 4, 2.5f);
  const FeatureMatrix xn = Gaussian(10, 4, 1, 3, &rng);
  auto fit = LinearReconstruction::Fit(xo, xn, xo.topRows(3), xn.topRows(3), {1});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->absolute_lambda(), 1);
  auto xr = fit->Reconstruct(Gaussian(2, 4, 1, 0, &rng));
  ASSERT_TRUE(xr.ok());
  const Eigen::RowVectorXf mean = xn.colwise().mean();
  for (int i = 0; i < 2; ++i) EXPECT_LT((xr->row(i) - mean).cwiseAbs().maxCoeff(), 1e-5f);
  // one training pair: the same
  auto single = LinearReconstruction::Fit(xn.topRows(1), xo.topRows(1), xn, xo, {1});
  ASSERT_TRUE(single.ok()) << single.status().ToString();
  auto xs = single->Reconstruct(xn);
  ASSERT_TRUE(xs.ok());
  for (int i = 0; i < xs->rows(); ++i) EXPECT_EQ(xs->row(i), xo.row(0)) << i;
}

TEST(LinearReconstruction, ErrorsNameTheArgument) {
  std::mt19937 rng(9);
  const FeatureMatrix x = Gaussian(8, 5, 1, 0, &rng), v = Gaussian(4, 5, 1, 0, &rng);
  FeatureMatrix nan = x;
  nan(3, 2) = std::numeric_limits<float>::quiet_NaN();
  FeatureMatrix inf = v;
  inf(1, 4) = std::numeric_limits<float>::infinity();
  const FeatureMatrix none(0, 5);
  const std::vector<double> l = {1};
  struct Case {
    StatusOr<LinearReconstruction> fit;
    const char* needle;
  };
  const Case cases[] = {
      {LinearReconstruction::Fit(none, none, v, v, l), "'occluded' is 0 x 5"},
      {LinearReconstruction::Fit(x, x.leftCols(4), v, v, l),
       "'clean' is 8 x 4, expected 8 x 5 like 'occluded'"},
      {LinearReconstruction::Fit(x, x.topRows(7), v, v, l), "'clean' is 7 x 5"},
      {LinearReconstruction::Fit(x, x, v.leftCols(3), v, l), "'val_occluded' is 4 x 3"},
      {LinearReconstruction::Fit(x, x, none, none, l), "'val_occluded' is 0 x 5"},
      {LinearReconstruction::Fit(x, x, v, v.topRows(3), l), "'val_clean' is 3 x 5"},
      {LinearReconstruction::Fit(nan, x, v, v, l), "'occluded' row 3, column 2 is nan"},
      {LinearReconstruction::Fit(x, nan, v, v, l), "'clean' row 3, column 2"},
      {LinearReconstruction::Fit(x, x, inf, v, l), "'val_occluded' row 1, column 4 is inf"},
      {LinearReconstruction::Fit(x, x, v, inf, l), "'val_clean' row 1, column 4"},
      {LinearReconstruction::Fit(x, x, v, v, {}), "'lambdas' is empty"},
      {LinearReconstruction::Fit(x, x, v, v, {1, 0}), "'lambdas' value 1 is 0"},
      {LinearReconstruction::Fit(x, x, v, v, {-1}), "'lambdas' value 0 is -1"},
      {LinearReconstruction::Fit(x, x, v, v, {std::nan("")}), "'lambdas' value 0 is nan"},
      {LinearReconstruction::Fit(x, x, v, v, {1e-11}),
       "expected a relative lambda in [1e-10, 1e10]"},
      {LinearReconstruction::Fit(x, x, v, v, {1, 1e11}), "'lambdas' value 1 is 1e+11"},
  };
  for (const Case& c : cases) {
    ASSERT_FALSE(c.fit.ok()) << c.needle;
    EXPECT_NE(c.fit.status().message().find(c.needle), std::string::npos)
        << c.fit.status().message();
    EXPECT_EQ(c.fit.status().message().rfind("LinearReconstruction: ", 0), 0u);
  }
  auto fit = LinearReconstruction::Fit(x, x, v, v, l);
  ASSERT_TRUE(fit.ok());
  auto wrong = fit->Reconstruct(v.leftCols(4));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("expected 5 values per row"), std::string::npos);
  auto bad = fit->Reconstruct(inf);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'occluded' row 1, column 4"), std::string::npos);
  auto empty = fit->Reconstruct(none);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->rows(), 0);
  EXPECT_EQ(empty->cols(), 5);
}

}  // namespace
}  // namespace posecast

#include "posecast/estimators/feature_reconstruction.h"

#include "omp_threads.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

using Eigen::Index;

// rows and columns per block of every product: fixed, so the arithmetic of each block, and with
// it the result, does not depend on the thread count
constexpr Index kBlock = 256;

Index Blocks(Index n) { return (n + kBlock - 1) / kBlock; }

// Eigen's products split themselves over OpenMP threads (the library is built with OpenMP for
// faiss), in an arithmetic that depends on their count, and nested in ParallelFor they
// oversubscribe the cores (the tests' small fits ran 13x slower). Here every product runs on
// the thread that calls it: OpenMP's thread count for the calling thread is 1 inside fn.

void ForEachBlock(size_t n, const std::function<void(size_t)>& fn, int threads) {
  ParallelFor(
      n,
      [&](size_t begin, size_t end) {
        const OmpThreads one(1);
        for (size_t i = begin; i < end; ++i) fn(i);
      },
      threads);
}

Index BlockSize(Index n, Index b) { return std::min(kBlock, n - b * kBlock); }

std::string Shape(Index rows, Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

Status Error(const std::string& message) {
  return InvalidArgumentError("LinearReconstruction: " + message);
}

Status CheckFinite(const char* name, const Eigen::Ref<const FeatureMatrix>& x) {
  if (x.allFinite()) return Status::Ok();
  for (Index i = 0; i < x.rows(); ++i) {
    for (Index j = 0; j < x.cols(); ++j) {
      if (!std::isfinite(x(i, j))) {
        return Error(std::string("'") + name + "' row " + std::to_string(i) + ", column " +
                     std::to_string(j) + " is " + Number(x(i, j)) + ", expected a finite value");
      }
    }
  }
  return Status::Ok();
}

Eigen::VectorXd ColumnMeans(const Eigen::Ref<const FeatureMatrix>& x) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(x.cols());
  for (Index i = 0; i < x.rows(); ++i) mean += x.row(i).cast<double>().transpose();
  return mean / static_cast<double>(x.rows());
}

// rows [begin, begin + rows) of x minus the mean, in double
Eigen::MatrixXd Centred(const Eigen::Ref<const FeatureMatrix>& x, Index begin, Index rows,
                        const Eigen::VectorXd& mean) {
  Eigen::MatrixXd c = x.middleRows(begin, rows).cast<double>();
  c.rowwise() -= mean.transpose();
  return c;
}

// T + lambda I = L D L^T, L unit lower bidiagonal: the pivots d and the multipliers l
struct TridiagonalFactor {
  Eigen::VectorXd d, l;
};

// lambda is the penalty, `relative` the lambda it came from (for the message)
StatusOr<TridiagonalFactor> Factor(const Eigen::VectorXd& diagonal,
                                   const Eigen::VectorXd& subdiagonal, double lambda,
                                   double relative) {
  const Index n = diagonal.size();
  TridiagonalFactor f{Eigen::VectorXd(n), Eigen::VectorXd(std::max<Index>(n - 1, 0))};
  f.d(0) = diagonal(0) + lambda;
  for (Index i = 0; i + 1 < n; ++i) {
    f.l(i) = subdiagonal(i) / f.d(i);
    f.d(i + 1) = diagonal(i + 1) + lambda - f.l(i) * subdiagonal(i);
  }
  // K is positive semi-definite, so every pivot is at least about lambda
  for (Index i = 0; i < n; ++i) {
    if (!(f.d(i) > 0) || !std::isfinite(f.d(i))) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "lambda %g (penalty %.3g) is too small for the Gram matrix: pivot %lld of "
                    "T + lambda I is %.3g, expected > 0",
                    relative, lambda, static_cast<long long>(i), f.d(i));
      return Error(buf);
    }
  }
  return f;
}

// b <- (T + lambda I)^-1 b, column by column
void Solve(const TridiagonalFactor& f, Eigen::MatrixXd* b) {
  const Index n = f.d.size();
  for (Index c = 0; c < b->cols(); ++c) {
    double* z = b->col(c).data();
    for (Index i = 1; i < n; ++i) z[i] -= f.l(i - 1) * z[i - 1];
    z[n - 1] /= f.d(n - 1);
    for (Index i = n - 2; i >= 0; --i) z[i] = z[i] / f.d(i) - f.l(i) * z[i + 1];
  }
}

Status CheckInputs(const Eigen::Ref<const FeatureMatrix>& occluded,
                   const Eigen::Ref<const FeatureMatrix>& clean,
                   const Eigen::Ref<const FeatureMatrix>& val_occluded,
                   const Eigen::Ref<const FeatureMatrix>& val_clean,
                   const std::vector<double>& lambdas) {
  if (occluded.rows() == 0 || occluded.cols() == 0) {
    return Error("'occluded' is " + Shape(occluded.rows(), occluded.cols()) +
                 ", expected N >= 1 training rows of D >= 1 values");
  }
  if (clean.rows() != occluded.rows() || clean.cols() != occluded.cols()) {
    return Error("'clean' is " + Shape(clean.rows(), clean.cols()) + ", expected " +
                 Shape(occluded.rows(), occluded.cols()) + " like 'occluded'");
  }
  if (val_occluded.rows() == 0 || val_occluded.cols() != occluded.cols()) {
    return Error("'val_occluded' is " + Shape(val_occluded.rows(), val_occluded.cols()) +
                 ", expected M >= 1 validation rows of " + std::to_string(occluded.cols()) +
                 " values like 'occluded'");
  }
  if (val_clean.rows() != val_occluded.rows() || val_clean.cols() != val_occluded.cols()) {
    return Error("'val_clean' is " + Shape(val_clean.rows(), val_clean.cols()) + ", expected " +
                 Shape(val_occluded.rows(), val_occluded.cols()) + " like 'val_occluded'");
  }
  POSECAST_RETURN_IF_ERROR(CheckFinite("occluded", occluded));
  POSECAST_RETURN_IF_ERROR(CheckFinite("clean", clean));
  POSECAST_RETURN_IF_ERROR(CheckFinite("val_occluded", val_occluded));
  POSECAST_RETURN_IF_ERROR(CheckFinite("val_clean", val_clean));
  if (lambdas.empty()) return Error("'lambdas' is empty, expected at least one lambda");
  for (size_t i = 0; i < lambdas.size(); ++i) {
    // below 1e-10 the penalty nears the rounding of K's eigenvalues (~1e-16 trace(K))
    if (!(lambdas[i] >= 1e-10 && lambdas[i] <= 1e10)) {
      return Error("'lambdas' value " + std::to_string(i) + " is " + Number(lambdas[i]) +
                   ", expected a relative lambda in [1e-10, 1e10]");
    }
  }
  return Status::Ok();
}

}  // namespace

std::vector<double> LinearReconstruction::DefaultLambdas() {
  return {1e-4, 1e-3, 1e-2, 1e-1, 1, 1e1, 1e2};
}

StatusOr<LinearReconstruction> LinearReconstruction::Fit(
    const Eigen::Ref<const FeatureMatrix>& occluded, const Eigen::Ref<const FeatureMatrix>& clean,
    const Eigen::Ref<const FeatureMatrix>& val_occluded,
    const Eigen::Ref<const FeatureMatrix>& val_clean, const std::vector<double>& lambdas,
    int threads) {
  POSECAST_RETURN_IF_ERROR(CheckInputs(occluded, clean, val_occluded, val_clean, lambdas));
  const Index n = occluded.rows(), dim = occluded.cols();
  LinearReconstruction r;
  r.threads_ = threads;
  r.lambdas_ = lambdas;
  r.mean_occluded_ = ColumnMeans(occluded);
  r.mean_clean_ = ColumnMeans(clean);
  r.occluded_rotated_ = Centred(occluded, 0, n, r.mean_occluded_);
  r.clean_rotated_ = Centred(clean, 0, n, r.mean_clean_);
  const Eigen::MatrixXd& xo = r.occluded_rotated_;

  // K = Xo_c Xo_c^T, its lower triangle by blocks, then mirrored
  Eigen::MatrixXd gram(n, n);
  std::vector<std::pair<Index, Index>> pairs;
  for (Index i = 0; i < Blocks(n); ++i)
    for (Index j = 0; j <= i; ++j) pairs.emplace_back(i, j);
  ForEachBlock(
      pairs.size(),
      [&](size_t p) {
        const auto [i, j] = pairs[p];
        gram.block(i * kBlock, j * kBlock, BlockSize(n, i), BlockSize(n, j)).noalias() =
            xo.middleRows(i * kBlock, BlockSize(n, i)) *
            xo.middleRows(j * kBlock, BlockSize(n, j)).transpose();
      },
      threads);
  for (Index j = 1; j < n; ++j)
    for (Index i = 0; i < j; ++i) gram(i, j) = gram(j, i);
  const double trace = gram.trace();
  r.trace_scale_ = trace > 0 ? trace / static_cast<double>(n) : 1.0;

  // K = Q T Q^T once for every lambda; the training rows rotated to Q^T Xo_c, Q^T Xn_c
  {
    const OmpThreads one(1);
    const Eigen::Tridiagonalization<Eigen::MatrixXd> tri(gram);
    gram.resize(0, 0);
    r.diagonal_ = tri.diagonal();
    r.subdiagonal_ = tri.subDiagonal();
    const auto qt = tri.matrixQ().transpose();
    const Index column_blocks = Blocks(dim);
    ForEachBlock(
        2 * column_blocks,
        [&](size_t t) {
          Eigen::MatrixXd& x =
              t < static_cast<size_t>(column_blocks) ? r.occluded_rotated_ : r.clean_rotated_;
          const Index b = static_cast<Index>(t) % column_blocks;
          auto columns = x.middleCols(b * kBlock, BlockSize(dim, b));
          qt.applyThisOnTheLeft(columns);
        },
        threads);
  }

  // the validation rows' Q^T Xo_c (x_o - mu_o), then each lambda's error
  const Index m = val_occluded.rows();
  Eigen::MatrixXd projected(n, m);
  ForEachBlock(
      Blocks(m),
      [&](size_t b) {
        const Index at = static_cast<Index>(b) * kBlock, rows = BlockSize(m, b);
        projected.middleCols(at, rows).noalias() =
            r.occluded_rotated_ * Centred(val_occluded, at, rows, r.mean_occluded_).transpose();
      },
      threads);
  r.validation_errors_.assign(lambdas.size(), 0.0);
  std::vector<Status> failed(lambdas.size(), Status::Ok());
  ForEachBlock(
      lambdas.size(),
      [&](size_t l) {
        StatusOr<TridiagonalFactor> f =
            Factor(r.diagonal_, r.subdiagonal_, lambdas[l] * r.trace_scale_, lambdas[l]);
        if (!f.ok()) {
          failed[l] = f.status();
          return;
        }
        double sum = 0;
        for (Index b = 0; b < Blocks(m); ++b) {
          const Index at = b * kBlock, rows = BlockSize(m, b);
          Eigen::MatrixXd y = projected.middleCols(at, rows);
          Solve(*f, &y);
          Eigen::MatrixXd residual = y.transpose() * r.clean_rotated_;
          residual.rowwise() += r.mean_clean_.transpose();
          residual -= val_clean.middleRows(at, rows).cast<double>();
          sum += residual.squaredNorm();
        }
        r.validation_errors_[l] = sum / (static_cast<double>(m) * static_cast<double>(dim));
      },
      threads);
  for (const Status& s : failed) POSECAST_RETURN_IF_ERROR(s);
  size_t best = 0;
  for (size_t l = 1; l < lambdas.size(); ++l)
    if (r.validation_errors_[l] < r.validation_errors_[best]) best = l;
  r.lambda_ = lambdas[best];
  r.absolute_lambda_ = r.lambda_ * r.trace_scale_;
  return r;
}

StatusOr<FeatureMatrix> LinearReconstruction::Reconstruct(
    const Eigen::Ref<const FeatureMatrix>& occluded) const {
  if (occluded.cols() != dimension()) {
    return Error("'occluded' is " + Shape(occluded.rows(), occluded.cols()) + ", expected " +
                 std::to_string(dimension()) + " values per row, as in training");
  }
  POSECAST_RETURN_IF_ERROR(CheckFinite("occluded", occluded));
  POSECAST_ASSIGN_OR_RETURN(TridiagonalFactor f,
                            Factor(diagonal_, subdiagonal_, absolute_lambda_, lambda_));
  const Index m = occluded.rows();
  FeatureMatrix out(m, dimension());
  ForEachBlock(
      Blocks(m),
      [&](size_t b) {
        const Index at = static_cast<Index>(b) * kBlock, rows = BlockSize(m, b);
        // x_r = mu_n + (Q^T Xn_c)^T (T + lambda I)^-1 (Q^T Xo_c) (x_o - mu_o)
        Eigen::MatrixXd y =
            occluded_rotated_ * Centred(occluded, at, rows, mean_occluded_).transpose();
        Solve(f, &y);
        Eigen::MatrixXd x = y.transpose() * clean_rotated_;
        x.rowwise() += mean_clean_.transpose();
        out.middleRows(at, rows) = x.cast<float>();
      },
      threads_);
  return out;
}

}  // namespace posecast

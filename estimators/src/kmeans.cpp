#include "posecast/estimators/kmeans.h"

#include <limits>
#include <string>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

double DistSq(const Eigen::Ref<const PointMatrix>& a, Eigen::Index i, const PointMatrix& c,
              Eigen::Index j) {
  return (a.row(i) - c.row(j)).squaredNorm();
}

// nearest centre of every point, ties to the lower centre index; returns how many changed
size_t Assign(const Eigen::Ref<const PointMatrix>& points, const PointMatrix& centres,
              std::vector<int>* assignment, std::vector<double>* dist_sq, int threads) {
  const size_t n = points.rows();
  std::vector<char> changed(n, 0);
  ParallelFor(
      n,
      [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
          int best = 0;
          double best_d = std::numeric_limits<double>::infinity();
          for (Eigen::Index j = 0; j < centres.rows(); ++j) {
            const double d = DistSq(points, i, centres, j);
            if (d < best_d) best_d = d, best = static_cast<int>(j);
          }
          changed[i] = (*assignment)[i] != best;
          (*assignment)[i] = best;
          (*dist_sq)[i] = best_d;
        }
      },
      threads, 64);
  size_t count = 0;
  for (char c : changed) count += c;
  return count;
}

}  // namespace

StatusOr<KMeansResult> KMeans(const Eigen::Ref<const PointMatrix>& points, int k,
                              const KMeansOptions& options) {
  const Eigen::Index n = points.rows();
  if (n == 0) return InvalidArgumentError("k-means: no points");
  if (k < 1 || k > n) {
    return InvalidArgumentError("k-means: 'k' must be in [1, " + std::to_string(n) + "], got " +
                                std::to_string(k));
  }
  if (!points.allFinite()) return InvalidArgumentError("k-means: a point has a non-finite value");

  // k-means++: each new centre is drawn with probability proportional to D(x)^2
  Rng rng(options.seed);
  KMeansResult r;
  r.centres.resize(k, points.cols());
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  Eigen::Index chosen = static_cast<Eigen::Index>(rng.UniformInt(n));
  for (int c = 0; c < k; ++c) {
    r.centres.row(c) = points.row(chosen);
    double total = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], DistSq(points, i, r.centres, c));
      total += d2[i];
    }
    if (c + 1 == k) break;
    if (total > 0) {
      const double u = rng.Uniform() * total;
      double acc = 0;
      chosen = -1;
      for (Eigen::Index i = 0; i < n; ++i) {
        acc += d2[i];
        if (d2[i] > 0 && acc > u) {
          chosen = i;
          break;
        }
      }
      // rounding can leave u beyond the final sum: take the last point still uncovered
      if (chosen < 0)
        for (Eigen::Index i = n - 1; i >= 0 && chosen < 0; --i)
          if (d2[i] > 0) chosen = i;
    } else {
      // every point coincides with a centre already: duplicates are all that is left
      chosen = static_cast<Eigen::Index>(rng.UniformInt(n));
    }
  }

  // Lloyd iterations
  r.assignment.assign(n, -1);
  std::vector<double> dist(n, 0);
  Assign(points, r.centres, &r.assignment, &dist, options.threads);
  for (r.iterations = 0; r.iterations < options.max_iterations;) {
    PointMatrix sums = PointMatrix::Zero(k, points.cols());
    std::vector<int> counts(k, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      sums.row(r.assignment[i]) += points.row(i);
      ++counts[r.assignment[i]];
    }
    for (int c = 0; c < k; ++c)
      if (counts[c] > 0) r.centres.row(c) = sums.row(c) / counts[c];
    ++r.iterations;
    if (Assign(points, r.centres, &r.assignment, &dist, options.threads) == 0) {
      r.converged = true;
      break;
    }
  }
  r.counts.assign(k, 0);
  r.inertia = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    ++r.counts[r.assignment[i]];
    r.inertia += dist[i];
  }
  return r;
}

}  // namespace posecast

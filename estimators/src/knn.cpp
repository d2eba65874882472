#include "posecast/estimators/knn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

bool Closer(const Neighbour& a, const Neighbour& b) {
  return a.distance_sq < b.distance_sq || (a.distance_sq == b.distance_sq && a.index < b.index);
}

// keeps the k best of `candidates` in ascending (distance, index) order
std::vector<Neighbour> TakeBest(std::vector<Neighbour> candidates, int k) {
  const size_t keep = std::min(candidates.size(), static_cast<size_t>(k));
  std::partial_sort(candidates.begin(), candidates.begin() + keep, candidates.end(), Closer);
  candidates.resize(keep);
  return candidates;
}

}  // namespace

double ExactDistanceSq(const float* a, const float* b, int dimension) {
  double sum = 0;
  for (int i = 0; i < dimension; ++i) {
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    sum += d * d;
  }
  return sum;
}

std::vector<std::vector<Neighbour>> NearestNeighbours(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    int k, const KnnSearchOptions& options, const Eigen::VectorXf* database_norms_sq) {
  POSECAST_CHECK(k > 0);
  POSECAST_CHECK(database.cols() == queries.cols());
  POSECAST_CHECK(queries.allFinite());
  const Eigen::Index n = database.rows(), m = queries.rows();
  const int dim = static_cast<int>(database.cols());
  std::vector<std::vector<Neighbour>> result(m);
  if (n == 0 || m == 0) return result;
  const int kk = static_cast<int>(std::min<Eigen::Index>(k, n));

  Eigen::VectorXf own_norms;
  if (!database_norms_sq) {
    own_norms = database.rowwise().squaredNorm();
    database_norms_sq = &own_norms;
  }
  POSECAST_CHECK(database_norms_sq->size() == n);
  const Eigen::VectorXf& fn = *database_norms_sq;
  const float max_fn = fn.maxCoeff();
  // a float dot product of length D is off by at most about D * eps * (||q||^2 + ||f||^2) / 2,
  // and so are the norms: rows within twice that of the k-th value are re-scored exactly
  const float gamma = (dim + 8) * std::numeric_limits<float>::epsilon();

  const Eigen::Index block = std::max(1, options.query_block);
  FeatureMatrix dist;  // block x N, row-major: one query's distances are contiguous
  for (Eigen::Index q0 = 0; q0 < m; q0 += block) {
    const Eigen::Index b = std::min(block, m - q0);
    const auto q = queries.middleRows(q0, b);
    const Eigen::VectorXf qn = q.rowwise().squaredNorm();
    dist.resize(b, n);
    // the matrix product over database chunks: each task owns a band of columns
    ParallelFor(
        static_cast<size_t>(n),
        [&](size_t begin, size_t end) {
          const Eigen::Index len = static_cast<Eigen::Index>(end - begin);
          auto band = dist.middleCols(begin, len);
          band.noalias() = -2.0f * (q * database.middleRows(begin, len).transpose());
          band.colwise() += qn;
          band.rowwise() += fn.segment(begin, len).transpose();
        },
        options.threads, static_cast<size_t>(std::max(1, options.database_chunk)));
    // partial selection per query, then exact re-scoring of the rows that could be in the top k
    ParallelFor(
        static_cast<size_t>(b),
        [&](size_t begin, size_t end) {
          std::vector<float> scratch(n);
          for (size_t r = begin; r < end; ++r) {
            const float* row = dist.row(r).data();
            std::copy(row, row + n, scratch.begin());
            std::nth_element(scratch.begin(), scratch.begin() + (kk - 1), scratch.end());
            const float tol = 2.0f * gamma * (qn[r] + max_fn) + std::numeric_limits<float>::min();
            const float limit = scratch[kk - 1] + tol;
            const float* qrow = q.row(r).data();
            std::vector<Neighbour> candidates;
            for (Eigen::Index i = 0; i < n; ++i)
              if (row[i] <= limit)
                candidates.push_back(
                    {static_cast<int>(i), ExactDistanceSq(qrow, database.row(i).data(), dim)});
            result[q0 + r] = TakeBest(std::move(candidates), kk);
          }
        },
        options.threads, 1);
  }
  return result;
}

std::vector<std::vector<Neighbour>> NearestNeighboursBruteForce(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    int k) {
  POSECAST_CHECK(k > 0);
  POSECAST_CHECK(database.cols() == queries.cols());
  const int dim = static_cast<int>(database.cols());
  std::vector<std::vector<Neighbour>> result(queries.rows());
  for (Eigen::Index r = 0; r < queries.rows(); ++r) {
    std::vector<Neighbour> all(database.rows());
    for (Eigen::Index i = 0; i < database.rows(); ++i)
      all[i] = {static_cast<int>(i),
                ExactDistanceSq(queries.row(r).data(), database.row(i).data(), dim)};
    result[r] = TakeBest(std::move(all), k);
  }
  return result;
}

std::vector<std::vector<Neighbour>> RescoreCandidates(
    const Eigen::Ref<const FeatureMatrix>& database, const Eigen::Ref<const FeatureMatrix>& queries,
    const std::vector<std::vector<int>>& candidates, int k) {
  POSECAST_CHECK(k > 0);
  POSECAST_CHECK(database.cols() == queries.cols());
  POSECAST_CHECK(static_cast<size_t>(queries.rows()) == candidates.size());
  const int dim = static_cast<int>(database.cols());
  std::vector<std::vector<Neighbour>> result(candidates.size());
  for (size_t r = 0; r < candidates.size(); ++r) {
    std::vector<int> ids;
    for (int i : candidates[r])
      if (i >= 0 && i < database.rows()) ids.push_back(i);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<Neighbour> scored;
    scored.reserve(ids.size());
    for (int i : ids)
      scored.push_back({i, ExactDistanceSq(queries.row(r).data(), database.row(i).data(), dim)});
    result[r] = TakeBest(std::move(scored), k);
  }
  return result;
}

StatusOr<KnnPoseEstimator> KnnPoseEstimator::Train(const FeatureMatrix& features,
                                                   const std::vector<Pose15>& poses, int k,
                                                   const KnnIndexSpec& index) {
  const size_t n = poses.size();
  if (n == 0) return InvalidArgumentError("k-NN training: the training set is empty");
  if (static_cast<size_t>(features.rows()) != n) {
    return InvalidArgumentError("k-NN training: " + std::to_string(features.rows()) +
                                " feature rows but " + std::to_string(n) + " poses");
  }
  if (features.cols() == 0) return InvalidArgumentError("k-NN training: features have no columns");
  if (k < 1 || static_cast<size_t>(k) > n) {
    return InvalidArgumentError("k-NN training: 'k' must be in [1, " + std::to_string(n) +
                                "], got " + std::to_string(k));
  }
  if (!features.allFinite()) {
    for (Eigen::Index i = 0; i < features.rows(); ++i)
      if (!features.row(i).allFinite())
        return InvalidArgumentError("k-NN training: feature row " + std::to_string(i) +
                                    " has a non-finite value");
  }
  KnnPoseEstimator e;
  e.features_ = features;
  e.norms_sq_ = features.rowwise().squaredNorm();
  e.poses_ = poses;
  e.k_ = k;
  e.index_spec_ = index;
  if (!index.exact()) {
    StatusOr<std::unique_ptr<KnnIndex>> built = KnnIndex::Build(features, index);
    if (!built.ok()) return built.status().WithContext("k-NN training");
    e.index_ = std::move(built).value();
  }
  return e;
}

StatusOr<std::vector<std::vector<Neighbour>>> KnnPoseEstimator::Neighbours(
    const Eigen::Ref<const FeatureMatrix>& queries, const KnnSearchOptions& options) const {
  if (k_ == 0) return InvalidArgumentError("k-NN estimate: the model is not trained");
  if (queries.cols() != features_.cols()) {
    return InvalidArgumentError("k-NN estimate: query features have " +
                                std::to_string(queries.cols()) + " values, the model expects " +
                                std::to_string(features_.cols()));
  }
  if (!queries.allFinite()) {
    for (Eigen::Index i = 0; i < queries.rows(); ++i)
      if (!queries.row(i).allFinite())
        return InvalidArgumentError("k-NN estimate: query row " + std::to_string(i) +
                                    " has a non-finite value");
  }
  if (!index_) return NearestNeighbours(features_, queries, k_, options, &norms_sq_);
  const int count = static_cast<int>(
      std::min<int64_t>(static_cast<int64_t>(k_) * index_->spec().refine, features_.rows()));
  return RescoreCandidates(features_, queries, index_->Search(queries, count, options.threads), k_);
}

StatusOr<std::vector<Pose15>> KnnPoseEstimator::Estimate(
    const Eigen::Ref<const FeatureMatrix>& queries, const KnnSearchOptions& options) const {
  POSECAST_ASSIGN_OR_RETURN(auto neighbours, Neighbours(queries, options));
  std::vector<Pose15> out;
  out.reserve(neighbours.size());
  std::vector<int> idx;
  for (const auto& list : neighbours) {
    idx.clear();
    for (const Neighbour& nb : list) idx.push_back(nb.index);
    out.push_back(MeanPose(poses_, idx));
  }
  return out;
}

}  // namespace posecast

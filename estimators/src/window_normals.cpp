// Normals from the k nearest points of a pixel window, once per frame (VishParams::frame_normals).
#include "posecast/estimators/vfh.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "image_window.h"
#include "posecast/core/parallel.h"
#include "window_simd.h"

namespace posecast {
namespace {

// the frame's padded coordinate images, kept across frames by the calling thread
internal::WindowGrid& ThreadGrid() {
  thread_local internal::WindowGrid grid;
  return grid;
}

// per-thread buffers of one point's search, kept across frames
struct PointBuffers {
  std::vector<float> d2, padded;
  std::vector<int> kept;
  internal::SmallestScratch select;
};

PointBuffers& ThreadBuffers() {
  thread_local PointBuffers buffers;
  return buffers;
}

}  // namespace

StatusOr<Eigen::Matrix3Xf> EstimateNormalsImageWindow(const PointCloud& cloud,
                                                      const Eigen::Vector3f& viewpoint,
                                                      const NormalParams& params, int window_px,
                                                      int threads) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  if (window_px < 1 || window_px > 50)
    return InvalidArgumentError("normals: the window must be in [1, 50] pixels, got " +
                                std::to_string(window_px));
  internal::WindowGrid& grid = ThreadGrid();
  // a border wide enough for the padded rows of the fast path
  const int pad = std::max(window_px, internal::PaddedSide(window_px) - 1 - window_px);
  POSECAST_RETURN_IF_ERROR(grid.Reset(cloud, pad).WithContext("normals"));
  const std::vector<int>& order = internal::WindowOrderByPixelDistance(window_px);
  const int side = 2 * window_px + 1;
  const int cells = side * side;
  const int n = cloud.size();
  Eigen::Matrix3Xf normals =
      Eigen::Matrix3Xf::Constant(3, n, std::numeric_limits<float>::quiet_NaN());
  const float r2 = params.radius_m * params.radius_m;
  const float* gx = grid.x();
  const float* gy = grid.y();
  const float* gz = grid.z();
  // cell offsets of the window positions from the centre, plain and in padded rows; the
  // first k positions in pixel-distance order (the point itself first)
  const int padded = internal::PaddedSide(window_px), padded_cells = padded * side;
  std::vector<int> offset(cells), padded_offset(padded_cells), first_others;
  for (int t = 0; t < cells; ++t)
    offset[t] = (t / side - window_px) * grid.stride() + t % side - window_px;
  for (int t = 0; t < padded_cells; ++t)
    padded_offset[t] = (t / padded - window_px) * grid.stride() + t % padded - window_px;
  for (int j = 0; j < std::min(params.k, cells); ++j)
    first_others.push_back(order[j] / side * padded + order[j] % side);
  // every point on its own: a chunk of points gives the same normals on any thread
  const auto points = [&](size_t begin, size_t end) {
    PointBuffers& b = ThreadBuffers();
    b.padded.resize(padded_cells);
    b.kept.resize(std::max(cells, padded_cells));
    float left_threshold = 0.f;  // as in MeanNeighbourDistancesImageWindow
    for (int i = static_cast<int>(begin); i < static_cast<int>(end); ++i) {
      const int first = grid.cell(i);
      const float guess =
          i > static_cast<int>(begin) && first == grid.cell(i - 1) + 1 ? left_threshold : 0.f;
      left_threshold = 0.f;
      int* kept = b.kept.data();
      int m = 0;
      if (params.k > 0 && params.k <= cells) {
        // the fast path: the exact threshold of the k nearest over padded rows
        float* v = b.padded.data();
        grid.WindowDistances2Padded(i, window_px, v);
        v[side / 2 * padded + side / 2] = 0.f;  // the point itself is one of them
        float bound = 0.f, threshold;
        for (int t : first_others) bound = std::max(bound, v[t]);
        if (!(bound < internal::kEmptyDistance2))
          bound = internal::LargestNonEmpty(v, padded_cells);
        if (internal::ThresholdOfSmallest(v, padded_cells, params.k, bound, &threshold, guess)) {
          left_threshold = threshold;
          // the cells packed in window order without a branch
          for (int t = 0; t < padded_cells; ++t) {
            kept[m] = first + padded_offset[t];
            m += v[t] < threshold;
          }
        }
      }
      if (m == 0) {
        grid.WindowDistances2(i, window_px, &b.d2);
        if (params.k > 0) {
          internal::KeepSmallest(b.d2, params.k, order, &b.select);
        } else {
          b.select.keep.resize(cells);
          for (int t = 0; t < cells; ++t) b.select.keep[t] = b.d2[t] <= r2;
        }
        for (int t = 0; t < cells; ++t)
          if (b.select.keep[t]) kept[m++] = first + offset[t];
      }
      if (m < 3) continue;
      // the covariance of the neighbourhood about its mean, the points in window order
      Eigen::Vector3f mean = Eigen::Vector3f::Zero();
      for (int j = 0; j < m; ++j) mean += Eigen::Vector3f(gx[kept[j]], gy[kept[j]], gz[kept[j]]);
      mean /= static_cast<float>(m);
      Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
      for (int j = 0; j < m; ++j) {
        const Eigen::Vector3f d = Eigen::Vector3f(gx[kept[j]], gy[kept[j]], gz[kept[j]]) - mean;
        cov.noalias() += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
      eig.computeDirect(cov);
      Eigen::Vector3f normal = eig.eigenvectors().col(0);
      if (!normal.allFinite() || normal.squaredNorm() < 0.5f) continue;
      if (normal.dot(viewpoint - cloud.points.col(i)) < 0) normal = -normal;
      normals.col(i) = normal.normalized();
    }
  };
  ParallelFor(n, points, threads, /*min_chunk=*/512);
  return normals;
}

}  // namespace posecast

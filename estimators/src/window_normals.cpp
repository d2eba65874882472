// Normals from the k nearest points of a pixel window, once per frame (VishParams::frame_normals).
#include "posecast/estimators/vfh.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "image_window.h"
#include "window_simd.h"

namespace posecast {
namespace {

// per-thread buffers of the window searches, kept across frames
struct WindowScratch {
  internal::WindowGrid grid;
  std::vector<float> d2, padded;
  std::vector<int> first_others, offset, padded_offset, kept;
  internal::SmallestScratch select;
};

WindowScratch& ThreadScratch() {
  thread_local WindowScratch scratch;
  return scratch;
}

}  // namespace

StatusOr<Eigen::Matrix3Xf> EstimateNormalsImageWindow(const PointCloud& cloud,
                                                      const Eigen::Vector3f& viewpoint,
                                                      const NormalParams& params, int window_px) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  if (window_px < 1 || window_px > 50)
    return InvalidArgumentError("normals: the window must be in [1, 50] pixels, got " +
                                std::to_string(window_px));
  WindowScratch& w = ThreadScratch();
  // a border wide enough for the padded rows of the fast path
  const int pad = std::max(window_px, internal::PaddedSide(window_px) - 1 - window_px);
  POSECAST_RETURN_IF_ERROR(w.grid.Reset(cloud, pad).WithContext("normals"));
  const std::vector<int>& order = internal::WindowOrderByPixelDistance(window_px);
  const int side = 2 * window_px + 1;
  const int cells = side * side;
  const int n = cloud.size();
  Eigen::Matrix3Xf normals =
      Eigen::Matrix3Xf::Constant(3, n, std::numeric_limits<float>::quiet_NaN());
  const float r2 = params.radius_m * params.radius_m;
  const float* gx = w.grid.x();
  const float* gy = w.grid.y();
  const float* gz = w.grid.z();
  // cell offsets of the window positions from the centre, plain and in padded rows; the
  // first k positions in pixel-distance order (the point itself first)
  const int padded = internal::PaddedSide(window_px), padded_cells = padded * side;
  std::vector<int>& offset = w.offset;
  std::vector<int>& padded_offset = w.padded_offset;
  std::vector<int>& kept = w.kept;
  offset.resize(cells);
  padded_offset.resize(padded_cells);
  kept.reserve(cells);
  for (int t = 0; t < cells; ++t)
    offset[t] = (t / side - window_px) * w.grid.stride() + t % side - window_px;
  for (int t = 0; t < padded_cells; ++t)
    padded_offset[t] = (t / padded - window_px) * w.grid.stride() + t % padded - window_px;
  w.first_others.clear();
  for (int j = 0; j < std::min(params.k, cells); ++j)
    w.first_others.push_back(order[j] / side * padded + order[j] % side);
  w.padded.resize(padded_cells);
  float left_threshold = 0.f;  // as in MeanNeighbourDistancesImageWindow
  for (int i = 0; i < n; ++i) {
    const int first = w.grid.cell(i);
    const float guess = i > 0 && first == w.grid.cell(i - 1) + 1 ? left_threshold : 0.f;
    left_threshold = 0.f;
    kept.clear();
    int m = 0;
    if (params.k > 0 && params.k <= cells) {
      // the fast path: the exact threshold of the k nearest over padded rows
      float* v = w.padded.data();
      w.grid.WindowDistances2Padded(i, window_px, v);
      v[side / 2 * padded + side / 2] = 0.f;  // the point itself is one of them
      float bound = 0.f, threshold;
      for (int t : w.first_others) bound = std::max(bound, v[t]);
      if (!(bound < internal::kEmptyDistance2)) bound = internal::LargestNonEmpty(v, padded_cells);
      if (internal::ThresholdOfSmallest(v, padded_cells, params.k, bound, &threshold, guess)) {
        left_threshold = threshold;
        for (int t = 0; t < padded_cells; ++t)
          if (v[t] < threshold) kept.push_back(first + padded_offset[t]);
        m = params.k;
      }
    }
    if (m == 0) {
      w.grid.WindowDistances2(i, window_px, &w.d2);
      if (params.k > 0) {
        m = internal::KeepSmallest(w.d2, params.k, order, &w.select);
      } else {
        w.select.keep.resize(cells);
        for (int t = 0; t < cells; ++t) m += (w.select.keep[t] = w.d2[t] <= r2);
      }
      for (int t = 0; t < cells; ++t)
        if (w.select.keep[t]) kept.push_back(first + offset[t]);
    }
    if (m < 3) continue;
    // the covariance of the neighbourhood about its mean, the points in window order
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (int c : kept) mean += Eigen::Vector3f(gx[c], gy[c], gz[c]);
    mean /= static_cast<float>(m);
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    for (int c : kept) {
      const Eigen::Vector3f d = Eigen::Vector3f(gx[c], gy[c], gz[c]) - mean;
      cov.noalias() += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
    eig.computeDirect(cov);
    Eigen::Vector3f normal = eig.eigenvectors().col(0);
    if (!normal.allFinite() || normal.squaredNorm() < 0.5f) continue;
    if (normal.dot(viewpoint - cloud.points.col(i)) < 0) normal = -normal;
    normals.col(i) = normal.normalized();
  }
  return normals;
}

}  // namespace posecast

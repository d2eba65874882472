// The D of Eq. (2.3) from the pixel windows of the organised image (NeighbourSearch::kImageWindow).
#include "posecast/estimators/preprocessing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <optional>

#include "image_window.h"
#include "posecast/core/parallel.h"
#include "window_simd.h"

namespace posecast {

namespace {

// per image row, how many pixels before each column hold a point: the count of a window in
// one subtraction per row; and, for a cloud in pixel order, where each row's points start
struct RowCounts {
  int width = 0, height = 0;
  std::vector<int> before;  // height x (width + 1)
  std::vector<int> first;   // height + 1: the index of the row's first point (pixel order)
  void Reset(const PointCloud& cloud) {
    width = cloud.width;
    height = cloud.height;
    before.assign(static_cast<size_t>(height) * (width + 1), 0);
    for (int32_t p : cloud.pixel_index) before[p / width * (width + 1) + p % width + 1] = 1;
    first.assign(height + 1, 0);
    for (int r = 0; r < height; ++r) {
      for (int c = 0; c < width; ++c)
        before[r * (width + 1) + c + 1] += before[r * (width + 1) + c];
      first[r + 1] = first[r] + before[r * (width + 1) + width];
    }
  }
  int InWindow(int row, int col, int radius) const {
    const int c0 = std::max(0, col - radius), c1 = std::min(width - 1, col + radius);
    int m = 0;
    for (int r = std::max(0, row - radius); r <= std::min(height - 1, row + radius); ++r)
      m += before[r * (width + 1) + c1 + 1] - before[r * (width + 1) + c0];
    return m;
  }
};

// pixel indices strictly increasing: one point per pixel, row by row (DepthToPointCloud's
// order, which the filters keep); then a window row's points are one run of the cloud
bool InPixelOrder(const PointCloud& cloud) {
  for (size_t i = 1; i < cloud.pixel_index.size(); ++i)
    if (cloud.pixel_index[i] <= cloud.pixel_index[i - 1]) return false;
  return true;
}

// the D of a point by the widening window search from `from_px` on, for the rare point whose
// window holds fewer than k others (a rim, an isolated pixel): the window doubles up to the
// whole image. The distances are gathered row by row in window order, from the row runs of a
// cloud in pixel order or else through `grid`, and the k nearest summed in that order (as the
// window paths sum them)
double WidenedMeanDistance(const PointCloud& cloud, const PixelGrid* grid, const RowCounts& counts,
                           int i, int mean_k, int from_px, std::vector<float>* dist,
                           internal::SmallestScratch* select) {
  const int widest = std::max(cloud.width, cloud.height);
  const Eigen::Vector3f p = cloud.points.col(i);
  // the first window of the doubling sequence that holds k others, found by counting
  const int row = cloud.pixel_index[i] / cloud.width, col = cloud.pixel_index[i] % cloud.width;
  int w = std::min(from_px, widest);
  while (w < widest && counts.InWindow(row, col, w) - 1 < mean_k) w = std::min(2 * w, widest);
  dist->clear();
  // the largest distance to the row runs nearest the point's row, until they hold k others,
  // bounds the k-th smallest
  float bound = 0.f;
  if (grid) {
    grid->ForEachInWindow(i, w, [&](int j) {
      if (j != i) dist->push_back((cloud.points.col(j) - p).squaredNorm());
    });
  } else {
    const int stride = counts.width + 1;
    const int c0 = std::max(0, col - w), c1 = std::min(counts.width - 1, col + w);
    const int r0 = std::max(0, row - w), r1 = std::min(counts.height - 1, row + w);
    const auto run = [&](int r) {
      return std::pair{counts.first[r] + counts.before[r * stride + c0],
                       counts.first[r] + counts.before[r * stride + c1 + 1]};
    };
    int bounded = 0;
    for (int d = 0; bounded < mean_k && d <= w; ++d) {
      for (int side = 0; side < (d == 0 ? 1 : 2); ++side) {
        const int r = side == 0 ? row - d : row + d;
        if (r < r0 || r > r1) continue;
        const auto [a, b] = run(r);
        for (int j = a; j < b; ++j) {
          if (j == i) continue;
          bound = std::max(bound, (cloud.points.col(j) - p).squaredNorm());
          ++bounded;
        }
      }
    }
    if (bounded < mean_k) bound = std::numeric_limits<float>::max();
    for (int r = r0; r <= r1; ++r) {
      const auto [a, b] = run(r);
      for (int j = a; j < b; ++j)
        if (j != i) dist->push_back((cloud.points.col(j) - p).squaredNorm());
    }
  }
  const int m = static_cast<int>(dist->size());
  const int k = std::min(mean_k, m);
  if (k == 0) return 0.0;
  if (grid || k < mean_k) bound = *std::max_element(dist->begin(), dist->end());
  // the threshold search over whole SIMD registers; at a tie the counting selection
  dist->resize((m + 3) / 4 * 4, std::numeric_limits<float>::infinity());
  float threshold;
  if (internal::ThresholdOfSmallest(dist->data(), static_cast<int>(dist->size()), k, bound,
                                    &threshold)) {
    int kept = 0;  // packed in place, in window order
    for (int j = 0; j < m; ++j) {
      (*dist)[kept] = (*dist)[j];
      kept += (*dist)[j] < threshold;
    }
    return internal::SumOfRoots(dist->data(), kept) / k;
  }
  internal::KeepSmallestBelow(dist->data(), m, k, bound, select);
  // packed in window order, then summed
  int kept = 0;
  for (int j = 0; j < m; ++j) {
    (*dist)[kept] = (*dist)[j];
    kept += select->keep[j];
  }
  return internal::SumOfRoots(dist->data(), kept) / k;
}

// the frame's padded coordinate images, kept across frames by the calling thread
internal::WindowGrid& ThreadGrid() {
  thread_local internal::WindowGrid grid;
  return grid;
}

// per-thread buffers of one point's search, kept across frames
struct PointBuffers {
  std::vector<float> d2, padded, packed, dist;
  internal::SmallestScratch select;
};

PointBuffers& ThreadBuffers() {
  thread_local PointBuffers buffers;
  return buffers;
}

}  // namespace

StatusOr<std::vector<double>> MeanNeighbourDistancesImageWindow(const PointCloud& cloud, int mean_k,
                                                                int window_px, int threads) {
  if (mean_k < 1 || window_px < 1 || window_px > 50)
    return InvalidArgumentError(
        "outlier removal: k must be >= 1 and the window in [1, 50] pixels, "
        "got k " +
        std::to_string(mean_k) + ", window " + std::to_string(window_px));
  internal::WindowGrid& grid = ThreadGrid();
  // a border for the first widening too
  const int wide_px = 2 * window_px;
  // (and the padded rows of the fast path)
  const int pad = std::max(wide_px, internal::PaddedSide(window_px) - 1 - window_px);
  POSECAST_RETURN_IF_ERROR(grid.Reset(cloud, pad).WithContext("outlier removal"));
  const int widest = std::max(cloud.width, cloud.height);
  const int n = cloud.size();
  std::vector<double> out(n, 0.0);
  // the rim searches' counts and, for a cloud not in pixel order, its pixel grid, made before
  // the points are split between threads
  const bool ordered = InPixelOrder(cloud);
  RowCounts counts;
  counts.Reset(cloud);
  std::optional<PixelGrid> wider;
  if (!ordered) wider.emplace(*PixelGrid::Of(cloud));  // Reset checked the indices
  const std::vector<int>* orders[2] = {&internal::WindowOrderByPixelDistance(window_px),
                                       &internal::WindowOrderByPixelDistance(wide_px)};
  // the fast path: padded window rows, the first k others in pixel-distance order bound the
  // threshold of the k nearest
  const int side = 2 * window_px + 1, padded = internal::PaddedSide(window_px);
  const int cells = padded * side;
  std::vector<int> first_others;
  for (int t : *orders[0]) {
    if (t == side * side / 2) continue;  // the point itself
    if (static_cast<int>(first_others.size()) == mean_k) break;
    first_others.push_back(t / side * padded + t % side);
  }
  const bool fast = static_cast<int>(first_others.size()) == mean_k;
  // every point on its own: a chunk of points gives the same values on any thread
  const auto points = [&](size_t begin, size_t end) {
    PointBuffers& b = ThreadBuffers();
    b.padded.resize(cells);
    b.packed.resize(cells);
    // the threshold of the point to the left, a guess for the next one
    float left_threshold = 0.f;
    for (int i = static_cast<int>(begin); i < static_cast<int>(end); ++i) {
      const float guess = i > static_cast<int>(begin) && grid.cell(i) == grid.cell(i - 1) + 1
                              ? left_threshold
                              : 0.f;
      left_threshold = 0.f;
      if (fast) {
        float* v = b.padded.data();
        grid.WindowDistances2Padded(i, window_px, v);
        v[side / 2 * padded + side / 2] = std::numeric_limits<float>::infinity();  // the point
        float bound = 0.f, threshold;
        for (int t : first_others) bound = std::max(bound, v[t]);
        if (!(bound < internal::kEmptyDistance2)) {
          // an empty cell among them (a rim): the farthest point of the window bounds it
          bound = internal::LargestNonEmpty(v, cells);
        }
        if (internal::ThresholdOfSmallest(v, cells, mean_k, bound, &threshold, guess)) {
          left_threshold = threshold;
          // the k nearest in window order, row by row, as the general path sums them
          out[i] = internal::SumOfRootsBelow(v, cells, threshold, b.packed.data()) / mean_k;
          continue;
        }
      }
      int kept = 0, searched = 0;
      if (ordered) {
        // the window, or once doubled when the counts say it holds fewer than k others (a
        // rim, an isolated point), or the widening search beyond
        const int row = cloud.pixel_index[i] / cloud.width;
        const int col = cloud.pixel_index[i] % cloud.width;
        int radius = window_px;
        if (radius < widest && counts.InWindow(row, col, radius) - 1 < mean_k) radius = wide_px;
        if (radius == wide_px && wide_px < widest &&
            counts.InWindow(row, col, wide_px) - 1 < mean_k) {
          out[i] = WidenedMeanDistance(cloud, nullptr, counts, i, mean_k, 2 * wide_px, &b.dist,
                                       &b.select);
          continue;
        }
        grid.WindowDistances2(i, radius, &b.d2);
        b.d2[b.d2.size() / 2] = std::numeric_limits<float>::infinity();  // the point itself
        kept = internal::KeepSmallest(b.d2, mean_k, *orders[radius == wide_px], &b.select);
      } else {
        // the same search, the window's counts taken from the search itself
        for (int radius : {window_px, wide_px}) {
          grid.WindowDistances2(i, radius, &b.d2);
          b.d2[b.d2.size() / 2] = std::numeric_limits<float>::infinity();  // the point itself
          kept = internal::KeepSmallest(b.d2, mean_k, *orders[radius == wide_px], &b.select);
          searched = radius;
          if (kept >= mean_k || radius >= widest) break;
        }
        if (kept < mean_k && searched < widest) {
          out[i] = WidenedMeanDistance(cloud, &*wider, counts, i, mean_k, 2 * wide_px, &b.dist,
                                       &b.select);
          continue;
        }
      }
      if (kept == 0) continue;
      // the sum in window order, row by row
      double s = 0;
      for (size_t t = 0; t < b.d2.size(); ++t)
        s += b.select.keep[t] ? std::sqrt(static_cast<double>(b.d2[t])) : 0.0;
      out[i] = s / kept;
    }
  };
  ParallelFor(n, points, threads, /*min_chunk=*/512);
  return out;
}

}  // namespace posecast

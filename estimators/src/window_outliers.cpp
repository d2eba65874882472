// The D of Eq. (2.3) from the pixel windows of the organised image (NeighbourSearch::kImageWindow).
#include "posecast/estimators/preprocessing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <optional>

#include "image_window.h"
#include "window_simd.h"

namespace posecast {

namespace {

// the D of a point by the widening window search from `from_px` on, for the rare point whose
// window holds fewer than k others (a rim, an isolated pixel): the window doubles up to the
// whole image
// per image row, how many pixels before each column hold a point: the count of a window in
// one subtraction per row
struct RowCounts {
  int width = 0;
  std::vector<int> before;  // height x (width + 1)
  void Reset(const PointCloud& cloud) {
    width = cloud.width;
    before.assign(static_cast<size_t>(cloud.height) * (width + 1), 0);
    for (int32_t p : cloud.pixel_index) before[p / width * (width + 1) + p % width + 1] = 1;
    for (int r = 0; r < cloud.height; ++r)
      for (int c = 0; c < width; ++c)
        before[r * (width + 1) + c + 1] += before[r * (width + 1) + c];
  }
  int InWindow(int row, int col, int radius, int height) const {
    const int c0 = std::max(0, col - radius), c1 = std::min(width - 1, col + radius);
    int m = 0;
    for (int r = std::max(0, row - radius); r <= std::min(height - 1, row + radius); ++r)
      m += before[r * (width + 1) + c1 + 1] - before[r * (width + 1) + c0];
    return m;
  }
};

double WidenedMeanDistance(const PointCloud& cloud, const PixelGrid& grid, const RowCounts& counts,
                           int i, int mean_k, int from_px, std::vector<float>* dist) {
  const int widest = std::max(cloud.width, cloud.height);
  const Eigen::Vector3f p = cloud.points.col(i);
  // the first window of the doubling sequence that holds k others, found by counting
  const int row = cloud.pixel_index[i] / cloud.width, col = cloud.pixel_index[i] % cloud.width;
  int w = std::min(from_px, widest);
  while (w < widest && counts.InWindow(row, col, w, cloud.height) - 1 < mean_k)
    w = std::min(2 * w, widest);
  dist->clear();
  grid.ForEachInWindow(i, w, [&](int j) {
    if (j != i) dist->push_back((cloud.points.col(j) - p).squaredNorm());
  });
  const int k = std::min(mean_k, static_cast<int>(dist->size()));
  if (k == 0) return 0.0;
  std::nth_element(dist->begin(), dist->begin() + (k - 1), dist->end());
  double s = 0;
  for (int j = 0; j < k; ++j) s += std::sqrt(static_cast<double>((*dist)[j]));
  return s / k;
}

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

StatusOr<std::vector<double>> MeanNeighbourDistancesImageWindow(const PointCloud& cloud, int mean_k,
                                                                int window_px) {
  if (mean_k < 1 || window_px < 1 || window_px > 50)
    return InvalidArgumentError(
        "outlier removal: k must be >= 1 and the window in [1, 50] pixels, "
        "got k " +
        std::to_string(mean_k) + ", window " + std::to_string(window_px));
  WindowScratch& w = ThreadScratch();
  // a border for the first widening too
  const int wide_px = 2 * window_px;
  // (and the padded rows of the fast path)
  const int pad = std::max(wide_px, internal::PaddedSide(window_px) - 1 - window_px);
  POSECAST_RETURN_IF_ERROR(w.grid.Reset(cloud, pad).WithContext("outlier removal"));
  const int widest = std::max(cloud.width, cloud.height);
  const int n = cloud.size();
  std::vector<double> out(n, 0.0);
  std::optional<PixelGrid> wider;
  RowCounts counts;
  std::vector<float> dist;
  const std::vector<int>* orders[2] = {&internal::WindowOrderByPixelDistance(window_px),
                                       &internal::WindowOrderByPixelDistance(wide_px)};
  // the fast path: padded window rows, the first k others in pixel-distance order bound the
  // threshold of the k nearest
  const int side = 2 * window_px + 1, padded = internal::PaddedSide(window_px);
  const int cells = padded * side;
  w.padded.resize(cells);
  w.first_others.clear();
  for (int t : *orders[0]) {
    if (t == side * side / 2) continue;  // the point itself
    if (static_cast<int>(w.first_others.size()) == mean_k) break;
    w.first_others.push_back(t / side * padded + t % side);
  }
  // the threshold of the point to the left, a guess for the next one
  float left_threshold = 0.f;
  for (int i = 0; i < n; ++i) {
    const float guess = i > 0 && w.grid.cell(i) == w.grid.cell(i - 1) + 1 ? left_threshold : 0.f;
    left_threshold = 0.f;
    if (static_cast<int>(w.first_others.size()) == mean_k) {
      float* v = w.padded.data();
      w.grid.WindowDistances2Padded(i, window_px, v);
      v[side / 2 * padded + side / 2] = std::numeric_limits<float>::infinity();  // the point
      float bound = 0.f, threshold;
      for (int t : w.first_others) bound = std::max(bound, v[t]);
      if (!(bound < internal::kEmptyDistance2)) {
        // an empty cell among them (a rim): the farthest point of the window bounds it
        bound = internal::LargestNonEmpty(v, cells);
      }
      if (internal::ThresholdOfSmallest(v, cells, mean_k, bound, &threshold, guess)) {
        left_threshold = threshold;
        // the k nearest in window order, row by row, as the general path sums them
        out[i] = internal::SumOfRootsBelow(v, cells, threshold) / mean_k;
        continue;
      }
    }
    int kept = 0, searched = 0;
    // the window, then once doubled (a rim, an isolated point); beyond that the slow search
    for (int radius : {window_px, wide_px}) {
      w.grid.WindowDistances2(i, radius, &w.d2);
      w.d2[w.d2.size() / 2] = std::numeric_limits<float>::infinity();  // the point itself
      kept = internal::KeepSmallest(w.d2, mean_k, *orders[radius == wide_px], &w.select);
      searched = radius;
      if (kept >= mean_k || radius >= widest) break;
    }
    if (kept < mean_k && searched < widest) {
      if (!wider) {
        wider.emplace(*PixelGrid::Of(cloud));  // Reset checked the indices
        counts.Reset(cloud);
      }
      out[i] = WidenedMeanDistance(cloud, *wider, counts, i, mean_k, 2 * wide_px, &dist);
      continue;
    }
    if (kept == 0) continue;
    // the sum in window order, row by row
    double s = 0;
    for (size_t t = 0; t < w.d2.size(); ++t)
      s += w.select.keep[t] ? std::sqrt(static_cast<double>(w.d2[t])) : 0.0;
    out[i] = s / kept;
  }
  return out;
}

}  // namespace posecast

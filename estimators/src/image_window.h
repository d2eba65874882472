// The organised cloud as padded coordinate images, for the pixel-window neighbour searches of
// the outlier filter (NeighbourSearch::kImageWindow) and the frame normals
// (EstimateNormalsImageWindow). Private to estimators.
//
// Layout: three float images x, y, z of (width + 2 pad) x (height + 2 pad), row-major, the
// cloud's pixel (row, col) at (row + pad, col + pad). A pixel without a point, and the border,
// hold kEmptyCoordinate in all three, so the squared distance from any point to it is at least
// kEmptyDistance2: a window can then be read without a test per pixel. A pixel holds the last
// cloud point whose pixel index names it.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/point_cloud.h"

namespace posecast {
namespace internal {

/// Coordinate of an empty pixel (metres); far from every point the grid accepts.
constexpr float kEmptyCoordinate = 1e18f;
/// Squared distances at or above this are to an empty pixel.
constexpr float kEmptyDistance2 = 1e30f;

class WindowGrid {
 public:
  /// Fills the images from `cloud` with a border of `pad` pixels, reusing the buffers. Fails
  /// when the cloud has no pixel indices, an index lies outside its image, or a coordinate is
  /// not finite or beyond 1e9 m.
  Status Reset(const PointCloud& cloud, int pad);

  int stride() const { return stride_; }
  int pad() const { return pad_; }
  /// The padded cell of cloud point i.
  int cell(int i) const { return cell_[i]; }
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }

  /// Squared distances from point i to every cell of the (2 radius + 1)^2 window around it,
  /// row by row, into d2 (resized); radius <= pad. Empty cells give >= kEmptyDistance2.
  void WindowDistances2(int i, int radius, std::vector<float>* d2) const;
  /// The same distances with every window row padded to PaddedSide(radius) values, the extra
  /// ones and the point's own cell set to +infinity, into out (PaddedSide(radius) x side
  /// floats). Needs pad() >= PaddedSide(radius) - 1 - radius.
  void WindowDistances2Padded(int i, int radius, float* out) const;

 private:
  int stride_ = 0, pad_ = 0;
  std::vector<float> x_, y_, z_;
  std::vector<int> cell_;
};

/// A window row of 2 radius + 1 cells rounded up to a multiple of 4 (whole SIMD registers).
constexpr int PaddedSide(int radius) { return (2 * radius + 1 + 3) / 4 * 4; }

/// A threshold T with exactly `count` of v[0, n) below it, found by bracketing: [0, hi] holds
/// at least `count` values (hi >= the count-th smallest), and the bracket shrinks by guesses
/// that assume the count grows with the value (points on a surface), halving when a guess does
/// not help. A `guess` > 0 (a neighbouring pixel's threshold) is tried first and narrows the
/// bracket; any T found is one with exactly `count` values below it, so the guess changes only
/// the time. Returns false when no such T exists (ties at the count-th smallest value); the
/// values must be non-negative and not NaN.
bool ThresholdOfSmallest(const float* v, int n, int count, float hi, float* threshold,
                         float guess = 0.f);

/// Window positions t (row-major in a (2 radius + 1)^2 window) ordered by pixel distance from
/// the centre, then by t: the cells most likely to hold a point's nearest neighbours first.
const std::vector<int>& WindowOrderByPixelDistance(int radius);

/// Work space of KeepSmallest; `keep` holds its answer.
struct SmallestScratch {
  std::vector<uint8_t> keep;
  std::vector<uint32_t> bits;
  std::vector<uint8_t> bucket;
  std::vector<std::pair<float, int>> pairs;
};

/// Among the values d2[t] < kEmptyDistance2 (t in [0, n)), d2 non-negative, the `count`
/// smallest with ties going to the smaller t when more than `count` exist, else every such
/// value. Sets s->keep[t] to 1 for those and 0 for the rest, and returns how many were kept.
/// `order` is a permutation of [0, n) (WindowOrderByPixelDistance) whose first values bound the
/// search.
int KeepSmallest(const std::vector<float>& d2, int count, const std::vector<int>& order,
                 SmallestScratch* s);

/// KeepSmallest of d2[0, n) given `bound`, a value with at least `count` of d2 at or below it
/// (the largest of any `count` of them); returns `count`.
int KeepSmallestBelow(const float* d2, int n, int count, float bound, SmallestScratch* s);

}  // namespace internal
}  // namespace posecast

#include "image_window.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <string>

#include "window_simd.h"

namespace posecast {
namespace internal {

Status WindowGrid::Reset(const PointCloud& cloud, int pad) {
  const int n = cloud.size();
  if (static_cast<int>(cloud.pixel_index.size()) != n || cloud.width <= 0 || cloud.height <= 0)
    return InvalidArgumentError(
        "the image-window search needs the cloud's pixel indices (a cloud made by "
        "DepthToPointCloud)");
  pad_ = pad;
  stride_ = cloud.width + 2 * pad;
  const size_t cells = static_cast<size_t>(stride_) * (cloud.height + 2 * pad);
  // assign() keeps the capacity: no allocation after the first frame of a size
  x_.assign(cells, kEmptyCoordinate);
  y_.assign(cells, kEmptyCoordinate);
  z_.assign(cells, kEmptyCoordinate);
  cell_.resize(n);
  const int64_t pixels = static_cast<int64_t>(cloud.width) * cloud.height;
  for (int i = 0; i < n; ++i) {
    const int32_t p = cloud.pixel_index[i];
    if (p < 0 || p >= pixels)
      return InvalidArgumentError("pixel index " + std::to_string(p) + " outside the " +
                                  std::to_string(cloud.width) + " x " +
                                  std::to_string(cloud.height) + " image");
    const Eigen::Vector3f q = cloud.points.col(i);
    if (!(q.array().abs() <= 1e9f).all())
      return InvalidArgumentError("point " + std::to_string(i) +
                                  " has a non-finite coordinate or one beyond 1e9 m");
    const int c = (p / cloud.width + pad) * stride_ + p % cloud.width + pad;
    cell_[i] = c;
    x_[c] = q.x();
    y_[c] = q.y();
    z_[c] = q.z();
  }
  return Status::Ok();
}

namespace {

// the window's squared distances row by row; a compile-time side lets the compiler unroll and
// vectorise each row whole
template <int kSide>
void Distances2(const float* x, const float* y, const float* z, int c, int stride,
                float* __restrict out) {
  const float px = x[c], py = y[c], pz = z[c];
  for (int r = 0; r < kSide; ++r) {
    const int base = c + (r - kSide / 2) * stride - kSide / 2;
    const float* __restrict xs = x + base;
    const float* __restrict ys = y + base;
    const float* __restrict zs = z + base;
    // no test per cell: empty cells are far away (kEmptyCoordinate)
    for (int dc = 0; dc < kSide; ++dc) {
      const float dx = xs[dc] - px, dy = ys[dc] - py, dz = zs[dc] - pz;
      out[dc] = dx * dx + (dy * dy + dz * dz);  // as Eigen's squaredNorm() sums
    }
    out += kSide;
  }
}

void Distances2(int side, const float* x, const float* y, const float* z, int c, int stride,
                float* __restrict out) {
  const float px = x[c], py = y[c], pz = z[c];
  for (int r = 0; r < side; ++r) {
    const int base = c + (r - side / 2) * stride - side / 2;
    for (int dc = 0; dc < side; ++dc) {
      const float dx = x[base + dc] - px, dy = y[base + dc] - py, dz = z[base + dc] - pz;
      out[dc] = dx * dx + (dy * dy + dz * dz);  // as Eigen's squaredNorm() sums
    }
    out += side;
  }
}

}  // namespace

void WindowGrid::WindowDistances2(int i, int radius, std::vector<float>* d2) const {
  const int side = 2 * radius + 1;
  d2->resize(static_cast<size_t>(side) * side);
  const float *x = x_.data(), *y = y_.data(), *z = z_.data();
  // the default windows: 7 x 7 normals, 11 x 11 outliers and its first widening
  switch (side) {
    case 7: return Distances2<7>(x, y, z, cell_[i], stride_, d2->data());
    case 11: return Distances2<11>(x, y, z, cell_[i], stride_, d2->data());
    case 21: return Distances2<21>(x, y, z, cell_[i], stride_, d2->data());
    default: return Distances2(side, x, y, z, cell_[i], stride_, d2->data());
  }
}

namespace {

// the window's rows padded to kPadded values (whole SIMD registers); the extra cells of a row
// are read (they lie inside the border) and then overwritten with +infinity
template <int kSide, int kPadded>
void Distances2Padded(const float* x, const float* y, const float* z, int c, int stride,
                      float* __restrict out) {
  const float px = x[c], py = y[c], pz = z[c];
  for (int r = 0; r < kSide; ++r) {
    const int base = c + (r - kSide / 2) * stride - kSide / 2;
    const float* __restrict xs = x + base;
    const float* __restrict ys = y + base;
    const float* __restrict zs = z + base;
    for (int dc = 0; dc < kPadded; ++dc) {
      const float dx = xs[dc] - px, dy = ys[dc] - py, dz = zs[dc] - pz;
      out[dc] = dx * dx + (dy * dy + dz * dz);  // as Distances2
    }
    for (int dc = kSide; dc < kPadded; ++dc) out[dc] = std::numeric_limits<float>::infinity();
    out += kPadded;
  }
}

void Distances2Padded(int side, int padded, const float* x, const float* y, const float* z, int c,
                      int stride, float* __restrict out) {
  const float px = x[c], py = y[c], pz = z[c];
  for (int r = 0; r < side; ++r) {
    const int base = c + (r - side / 2) * stride - side / 2;
    for (int dc = 0; dc < side; ++dc) {
      const float dx = x[base + dc] - px, dy = y[base + dc] - py, dz = z[base + dc] - pz;
      out[dc] = dx * dx + (dy * dy + dz * dz);
    }
    for (int dc = side; dc < padded; ++dc) out[dc] = std::numeric_limits<float>::infinity();
    out += padded;
  }
}

}  // namespace

void WindowGrid::WindowDistances2Padded(int i, int radius, float* out) const {
  const int side = 2 * radius + 1, padded = PaddedSide(radius);
  const float *x = x_.data(), *y = y_.data(), *z = z_.data();
  switch (side) {
    case 7: Distances2Padded<7, 8>(x, y, z, cell_[i], stride_, out); break;
    case 11: Distances2Padded<11, 12>(x, y, z, cell_[i], stride_, out); break;
    default: Distances2Padded(side, padded, x, y, z, cell_[i], stride_, out);
  }
}

namespace {

constexpr int kFew = 16;

// the threshold when [lo, hi) holds at most kFew values and the rank-th smallest of them
// (rank >= 1) is the last one to keep: those values sorted, the threshold just above it
bool FromFew(const float* __restrict v, int n, int rank, uint32_t lo_b, uint32_t hi_b,
             float* threshold) {
  float few[kFew];
  int m = 0;
  const float lo_v = FromBits(lo_b), hi_v = FromBits(hi_b);
#ifdef __SSE2__
  const __m128 lo4 = _mm_set1_ps(lo_v), hi4 = _mm_set1_ps(hi_v);
  for (int j = 0; j < n; j += 4) {
    const __m128 x = _mm_loadu_ps(v + j);
    for (int b = _mm_movemask_ps(_mm_and_ps(_mm_cmpge_ps(x, lo4), _mm_cmplt_ps(x, hi4))); b != 0;
         b &= b - 1)
      few[m++] = v[j + __builtin_ctz(b)];
  }
#else
  for (int j = 0; j < n; ++j)
    if (v[j] >= lo_v && v[j] < hi_v) few[m++] = v[j];
#endif
  // the rank-th smallest x by counting, without a sort: #{< x} < rank <= #{<= x}; the next
  // value equals it (a tie) when #{<= x} > rank
  for (int j = 0; j < m; ++j) {
    int lt = 0, le = 0;
    for (int q = 0; q < m; ++q) {
      lt += few[q] < few[j];
      le += few[q] <= few[j];
    }
    if (lt < rank && rank <= le) {
      if (le > rank) return false;  // ties
      *threshold = FromBits(Bits(few[j]) + 1);
      return true;
    }
  }
  return false;  // not reached: rank <= m
}

}  // namespace

bool ThresholdOfSmallest(const float* v, int n, int count, float hi, float* threshold,
                         float guess) {
  // thresholds as float bits: non-negative floats order as their bits. f(T) = CountBelow(T);
  // f(lo) < count <= f(hi) throughout
  uint32_t lo_b = 0, hi_b = Bits(hi) + 1;
  int f_lo = 0, f_hi = -1;  // -1: f(hi) not counted yet
  // the guess (a neighbouring pixel's threshold), then two thresholds about the count's
  // proportional estimate from it, counted in one pass: on a surface the count grows about
  // linearly with the squared distance
  const auto narrow = [&](float t, int c) {
    if (c < count) {
      if (Bits(t) > lo_b) lo_b = Bits(t), f_lo = c;
    } else if (Bits(t) < hi_b) {
      hi_b = Bits(t), f_hi = c;
    }
  };
  if (guess > 0.f && Bits(guess) < hi_b) {
    const int c = CountBelow(v, n, guess);
    if (c == count) {
      *threshold = guess;
      return true;
    }
    narrow(guess, c);
    if (c > 0) {
      const float estimate = guess * ((count + 0.5f) / c), spread = 4.f / count;
      const float t1 = estimate * (1.f - spread), t2 = estimate * (1.f + spread);
      if (t1 > 0.f && Bits(t2) < hi_b) {
        int c1, c2;
        CountBelow2(v, n, t1, t2, &c1, &c2);
        if (c1 == count || c2 == count) {
          *threshold = c1 == count ? t1 : t2;
          return true;
        }
        narrow(t1, c1);
        narrow(t2, c2);
      }
    }
  }
  if (f_hi < 0) {
    f_hi = CountBelow(v, n, FromBits(hi_b));
    if (f_hi < count) return false;
  }
  // regula falsi on f - (count + 1/2) with the Illinois weights (an end kept twice in a row
  // counts half), a halving after two guesses that did not halve the bracket
  float g_lo = f_lo - (count + 0.5f), g_hi = f_hi - (count + 0.5f);
  int kept_side = 0, slow = 0;
  while (f_hi != count) {
    const uint32_t width = hi_b - lo_b;
    if (width <= 1) return false;  // f jumps past count at one value: ties
    if (f_hi - f_lo <= kFew) return FromFew(v, n, count - f_lo, lo_b, hi_b, threshold);
    // guesses and halvings in value (not bit) space: the bracket starts at 0
    const float lo_v = FromBits(lo_b), hi_v = FromBits(hi_b);
    const float at = slow < 2 ? g_lo / (g_lo - g_hi) : 0.5f;
    const uint32_t mid = std::clamp(Bits(lo_v + (hi_v - lo_v) * at), lo_b + 1, hi_b - 1);
    const int c = CountBelow(v, n, FromBits(mid));
    if (c < count) {
      lo_b = mid;
      f_lo = c;
      g_lo = c - (count + 0.5f);
      if (kept_side == 1) g_hi *= 0.5f;
      kept_side = 1;
    } else {
      hi_b = mid;
      f_hi = c;
      g_hi = c - (count + 0.5f);
      if (kept_side == -1) g_lo *= 0.5f;
      kept_side = -1;
    }
    slow = FromBits(hi_b) - FromBits(lo_b) > 0.5f * (hi_v - lo_v) ? slow + 1 : 0;
    if (slow > 2) slow = 0;  // after the halving, guesses again
  }
  *threshold = FromBits(hi_b);
  return true;
}

const std::vector<int>& WindowOrderByPixelDistance(int radius) {
  static std::mutex mutex;
  static std::map<int, std::vector<int>> orders;
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<int>& order = orders[radius];
  if (order.empty()) {
    const int side = 2 * radius + 1;
    order.resize(static_cast<size_t>(side) * side);
    for (size_t t = 0; t < order.size(); ++t) order[t] = static_cast<int>(t);
    const auto rho2 = [&](int t) {
      const int dr = t / side - radius, dc = t % side - radius;
      return dr * dr + dc * dc;
    };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rho2(a) < rho2(b); });
  }
  return order;
}

int KeepSmallest(const std::vector<float>& d2, int count, const std::vector<int>& order,
                 SmallestScratch* s) {
  const int n = static_cast<int>(d2.size());
  s->keep.resize(n);
  uint8_t* __restrict keep = s->keep.data();
  // the largest of the first `count` points in pixel-distance order bounds the count-th
  // smallest distance: only cells at or below it can be among the nearest
  float bound = 0.f;
  int seen = 0;
  const int first = std::min(count, n);
  for (int j = 0; j < first; ++j) bound = std::max(bound, d2[order[j]]);
  if (bound < kEmptyDistance2) {
    seen = first;  // the common case: no empty cell among them
  } else {
    bound = 0.f;
    for (int t : order) {
      const float v = d2[t];
      if (v < kEmptyDistance2) {
        bound = std::max(bound, v);
        if (++seen == count) break;
      }
    }
  }
  if (seen < count) {
    int m = 0;
    for (int t = 0; t < n; ++t) m += (keep[t] = d2[t] < kEmptyDistance2);
    return m;
  }
  return KeepSmallestBelow(d2.data(), n, count, bound, s);
}

int KeepSmallestBelow(const float* d2, int n, int count, float bound, SmallestScratch* s) {
  s->keep.resize(n);
  uint8_t* __restrict keep = s->keep.data();
  // a counting selection: the cells at or below the bound go into kBuckets buckets by the
  // float bits of their distance^2 (exponent and three mantissa bits: a bucket spans 9 % of
  // distance^2; the lowest takes everything below bound / 2^31), bucket kBuckets those above.
  // Non-negative floats order as their bits. The buckets below the one holding the count-th
  // smallest are kept whole; only that one is searched.
  constexpr int kBuckets = 255;
  s->bits.resize(n);
  s->bucket.resize(n);
  uint32_t* __restrict bits = s->bits.data();
  uint8_t* __restrict bucket = s->bucket.data();
  std::memcpy(bits, d2, sizeof(float) * n);
  uint32_t bound_bits;
  std::memcpy(&bound_bits, &bound, sizeof bound_bits);
  const int top = static_cast<int>(bound_bits >> 20);
  for (int t = 0; t < n; ++t) {
    const int in =
        std::max(0, kBuckets - 1 - (top - static_cast<int>(std::min(bits[t], bound_bits) >> 20)));
    bucket[t] = static_cast<uint8_t>(bits[t] <= bound_bits ? in : kBuckets);
  }
  int counts[kBuckets + 1] = {};
  for (int t = 0; t < n; ++t) ++counts[bucket[t]];
  // the split bucket, from the top: the count-th smallest lies near the bound
  const int m = n - counts[kBuckets];
  int split = kBuckets - 1, above = 0;
  while (m - above - counts[split] >= count) above += counts[split--];
  const int need = count - (m - above - counts[split]);
  const int last_whole = counts[split] == need ? split : split - 1;
  if (last_whole == split) {
    for (int t = 0; t < n; ++t) keep[t] = bucket[t] <= last_whole;
    return count;
  }
  // (distance, position) pairs of the split bucket: ties go to the earlier cell
  s->pairs.clear();
  for (int t = 0; t < n; ++t) {
    keep[t] = bucket[t] <= last_whole;
    if (bucket[t] == split) s->pairs.emplace_back(d2[t], t);
  }
  std::nth_element(s->pairs.begin(), s->pairs.begin() + (need - 1), s->pairs.end());
  for (int j = 0; j < need; ++j) keep[s->pairs[j].second] = 1;
  return count;
}

}  // namespace internal
}  // namespace posecast

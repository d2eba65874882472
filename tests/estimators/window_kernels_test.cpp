// The exact kernels of the pixel-window searches (estimators/src/image_window.h, window_simd.h)
// against brute force on random values: the threshold of the k smallest, whatever the guess,
// the counting selection, the counts and the sums of roots in window order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "image_window.h"
#include "window_simd.h"

namespace posecast {
namespace internal {
namespace {

// n non-negative values like a window's squared distances: a surface's (growing about
// linearly with the rank), some ties, some empty cells, +infinity padding at the end
std::vector<float> RandomWindow(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) {
    x = 0.01f * u(rng);
    const float r = u(rng);
    if (r < 0.05f) x = kEmptyDistance2 * 2;  // an empty cell
    if (r > 0.97f) x = 0.005f;               // a tie with its kind
    if (r > 0.995f) x = 0.f;                 // the point itself, for normals
  }
  for (int j = std::max(0, n - 4); j < n; ++j)
    if (u(rng) < 0.5f) v[j] = std::numeric_limits<float>::infinity();
  return v;
}

TEST(WindowKernels, ThresholdOfSmallestHasExactlyCountBelowOrReportsATie) {
  std::mt19937 rng(5);
  int found = 0, ties = 0, guessed = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int n = 4 * std::uniform_int_distribution<int>(1, 40)(rng);
    const std::vector<float> v = RandomWindow(rng, n);
    std::vector<float> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const int count = std::uniform_int_distribution<int>(1, n - 1)(rng);
    if (!(sorted[count - 1] < kEmptyDistance2)) continue;  // the callers bound below empties
    // a bound: the largest of `count` values, the k-th smallest at least
    std::vector<float> pick = v;
    std::shuffle(pick.begin(), pick.end(), rng);
    float hi = 0.f;
    int taken = 0;
    for (float x : pick)
      if (x < kEmptyDistance2 && taken < count) hi = std::max(hi, x), ++taken;
    if (taken < count) hi = sorted[count - 1];
    // no guess, a near one, a far one
    const float exact = sorted[count - 1];
    const float guesses[3] = {0.f, exact * 1.03f, exact * 3.f + 1e-4f};
    const float guess = guesses[trial % 3];
    float t = -1.f;
    const bool ok = ThresholdOfSmallest(v.data(), n, count, hi, &t, guess);
    const bool tie = count < n && sorted[count] == sorted[count - 1];
    ASSERT_EQ(ok, !tie) << "trial " << trial;
    if (!ok) {
      ++ties;
      continue;
    }
    ++found;
    guessed += guess > 0.f;
    int below = 0;
    for (float x : v) below += x < t;
    ASSERT_EQ(below, count) << "trial " << trial << " guess " << guess;
  }
  EXPECT_GT(found, 10000);
  EXPECT_GT(ties, 100);
  EXPECT_GT(guessed, 5000);
}

TEST(WindowKernels, KeepSmallestBelowKeepsTheKSmallestTiesToTheEarlier) {
  std::mt19937 rng(6);
  SmallestScratch s;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = std::uniform_int_distribution<int>(2, 600)(rng);
    std::vector<float> v = RandomWindow(rng, n);
    for (float& x : v) x = std::min(x, 1.f);  // gathered distances: no empty cells
    const int count = std::uniform_int_distribution<int>(1, n)(rng);
    std::vector<std::pair<float, int>> ref(n);
    for (int j = 0; j < n; ++j) ref[j] = {v[j], j};
    std::sort(ref.begin(), ref.end());
    const float bound = *std::max_element(v.begin(), v.end());
    ASSERT_EQ(KeepSmallestBelow(v.data(), n, count, bound, &s), count);
    std::vector<uint8_t> want(n, 0);
    for (int j = 0; j < count; ++j) want[ref[j].second] = 1;
    ASSERT_EQ(std::vector<uint8_t>(s.keep.begin(), s.keep.begin() + n), want) << trial;
  }
}

TEST(WindowKernels, CountsAndSumsOfRootsEqualThePlainLoops) {
  std::mt19937 rng(7);
  std::vector<float> scratch(400);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 4 * std::uniform_int_distribution<int>(1, 100)(rng);
    const std::vector<float> v = RandomWindow(rng, n);
    const float t1 = v[trial % n] + 1e-4f, t2 = 0.004f;
    int c1 = 0, c2 = 0;
    double plain = 0;
    for (float x : v) {
      c1 += x < t1;
      c2 += x < t2;
      if (x < t1) plain += std::sqrt(static_cast<double>(x));
    }
    EXPECT_EQ(CountBelow(v.data(), n, t1), c1);
    int a = -1, b = -1;
    CountBelow2(v.data(), n, t1, t2, &a, &b);
    EXPECT_EQ(a, c1);
    EXPECT_EQ(b, c2);
    // the same sum in the same order: the same bytes
    const double fast = SumOfRootsBelow(v.data(), n, t1, scratch.data());
    EXPECT_EQ(std::memcmp(&fast, &plain, sizeof fast), 0) << trial;
  }
}

}  // namespace
}  // namespace internal
}  // namespace posecast

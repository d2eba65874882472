// Small SSE2 loops over the padded window rows of image_window.cpp (a scalar loop elsewhere);
// SSE2 is part of x86-64, so no flag changes the build. Private to estimators.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "image_window.h"

namespace posecast {
namespace internal {

inline uint32_t Bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

inline float FromBits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// how many of v[0, n) lie below t, n a multiple of 4; SSE2 is part of x86-64
inline int CountBelow(const float* __restrict v, int n, float t) {
#ifdef __SSE2__
  const __m128 tt = _mm_set1_ps(t);
  __m128i c = _mm_setzero_si128();
  for (int j = 0; j < n; j += 4)
    c = _mm_sub_epi32(c, _mm_castps_si128(_mm_cmplt_ps(_mm_loadu_ps(v + j), tt)));
  c = _mm_add_epi32(c, _mm_shuffle_epi32(c, _MM_SHUFFLE(1, 0, 3, 2)));
  c = _mm_add_epi32(c, _mm_shuffle_epi32(c, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(c);
#else
  int c = 0;
  for (int j = 0; j < n; ++j) c += v[j] < t;
  return c;
#endif
}

// how many of v[0, n) lie below t1 and below t2, in one pass (n a multiple of 4)
inline void CountBelow2(const float* __restrict v, int n, float t1, float t2, int* c1, int* c2) {
#ifdef __SSE2__
  const __m128 a = _mm_set1_ps(t1), b = _mm_set1_ps(t2);
  __m128i ca = _mm_setzero_si128(), cb = _mm_setzero_si128();
  for (int j = 0; j < n; j += 4) {
    const __m128 x = _mm_loadu_ps(v + j);
    ca = _mm_sub_epi32(ca, _mm_castps_si128(_mm_cmplt_ps(x, a)));
    cb = _mm_sub_epi32(cb, _mm_castps_si128(_mm_cmplt_ps(x, b)));
  }
  // the two sums side by side: (a0+a1, b0+b1, a2+a3, b2+b3) then across
  const __m128i lo = _mm_unpacklo_epi32(ca, cb), hi = _mm_unpackhi_epi32(ca, cb);
  const __m128i s = _mm_add_epi32(lo, hi);
  const __m128i t = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(1, 0, 3, 2)));
  *c1 = _mm_cvtsi128_si32(t);
  *c2 = _mm_cvtsi128_si32(_mm_shuffle_epi32(t, _MM_SHUFFLE(1, 1, 1, 1)));
#else
  int a = 0, b = 0;
  for (int j = 0; j < n; ++j) {
    a += v[j] < t1;
    b += v[j] < t2;
  }
  *c1 = a;
  *c2 = b;
#endif
}

// the sum of sqrt(double(p[j])) for j in [0, m), in order; the roots two at a time (SSE2's
// sqrtpd rounds as std::sqrt does), the sum one by one
inline double SumOfRoots(const float* __restrict p, int m) {
  double s = 0;
  int j = 0;
#ifdef __SSE2__
  for (; j + 2 <= m; j += 2) {
    alignas(16) double r[2];
    _mm_store_pd(r, _mm_sqrt_pd(_mm_cvtps_pd(
                        _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p + j))))));
    s += r[0];
    s += r[1];
  }
#endif
  for (; j < m; ++j) s += std::sqrt(static_cast<double>(p[j]));
  return s;
}

// the sum of sqrt(v[j]) over v[j] < t, in order of j; `scratch` holds n floats. The values
// are packed first without a branch, so the roots run without mispredictions
inline double SumOfRootsBelow(const float* __restrict v, int n, float t,
                              float* __restrict scratch) {
  int m = 0;
  for (int j = 0; j < n; ++j) {
    scratch[m] = v[j];
    m += v[j] < t;
  }
  return SumOfRoots(scratch, m);
}

// the largest of v[0, n) below kEmptyDistance2, 0 if none (n a multiple of 4)
inline float LargestNonEmpty(const float* __restrict v, int n) {
#ifdef __SSE2__
  const __m128 empty = _mm_set1_ps(kEmptyDistance2);
  __m128 m = _mm_setzero_ps();
  for (int j = 0; j < n; j += 4) {
    const __m128 x = _mm_loadu_ps(v + j);
    m = _mm_max_ps(m, _mm_and_ps(x, _mm_cmplt_ps(x, empty)));
  }
  m = _mm_max_ps(m, _mm_movehl_ps(m, m));
  m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
  return _mm_cvtss_f32(m);
#else
  float b = 0.f;
  for (int j = 0; j < n; ++j) b = std::max(b, v[j] < kEmptyDistance2 ? v[j] : 0.f);
  return b;
#endif
}

}  // namespace internal
}  // namespace posecast

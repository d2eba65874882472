// Seeded random numbers: one seed drives a run, and the same seed gives the same bytes.
//
// The generator is xoshiro256** seeded through SplitMix64, with its own uniform and normal
// transforms (std:: distributions differ between standard libraries, ours do not). Work that
// runs in parallel takes a generator per item from Rng::Stream(seed, a, b), so results do not
// depend on how items are scheduled over threads.
#pragma once

#include <cstdint>

namespace posecast {

/// A small, fast, seedable generator with reproducible distributions.
class Rng {
 public:
  /// Seeds the generator; two generators with the same seed produce the same sequence.
  explicit Rng(uint64_t seed = 0);

  /// A generator for sub-stream (a, b) of a run seeded with `seed`, e.g. (frame, tile).
  static Rng Stream(uint64_t seed, uint64_t a, uint64_t b = 0);

  /// The next 64 random bits.
  uint64_t NextU64();
  /// Uniform in [0, 1), 53 random bits.
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n); n must be positive.
  uint64_t UniformInt(uint64_t n);
  /// Standard normal N(0, 1) by the Box-Muller transform.
  double Normal();
  /// Normal with mean and standard deviation.
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace posecast

// Private: OpenMP's thread count for the calling thread, set for a scope and restored. The
// estimators library is built with OpenMP (faiss needs it), so Eigen's matrix products start
// OpenMP threads of their own: inside posecast's own ParallelFor that oversubscribes the cores
// (measured 13x slower in the reconstruction's fit) and makes the split of a product depend on
// OpenMP's thread count. Code that parallelises itself holds OmpThreads one(1) in each chunk.
#pragma once

#include <omp.h>

namespace posecast {

class OmpThreads {
 public:
  explicit OmpThreads(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~OmpThreads() { omp_set_num_threads(saved_); }
  OmpThreads(const OmpThreads&) = delete;
  OmpThreads& operator=(const OmpThreads&) = delete;

 private:
  int saved_;
};

}  // namespace posecast

#include "posecast/core/parallel.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <thread>
#include <vector>

namespace posecast {

int DefaultThreadCount() {
  if (const char* env = std::getenv("POSECAST_THREADS")) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

void ParallelFor(size_t n, const std::function<void(size_t, size_t)>& fn, int threads,
                 size_t min_chunk) {
  if (n == 0) return;
  if (threads <= 0) threads = DefaultThreadCount();
  min_chunk = std::max<size_t>(1, min_chunk);
  const size_t max_chunks = (n + min_chunk - 1) / min_chunk;
  const size_t chunks = std::min<size_t>(static_cast<size_t>(threads), max_chunks);
  if (chunks <= 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> workers;
  std::vector<std::exception_ptr> errors(chunks);
  workers.reserve(chunks - 1);
  auto run = [&](size_t c) {
    const size_t begin = n * c / chunks;
    const size_t end = n * (c + 1) / chunks;
    try {
      fn(begin, end);
    } catch (...) {
      errors[c] = std::current_exception();
    }
  };
  for (size_t c = 1; c < chunks; ++c) workers.emplace_back(run, c);
  run(0);
  for (std::thread& t : workers) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace posecast

// Parallel loops over both cores with a schedule that never changes results.
#pragma once

#include <cstddef>
#include <functional>

namespace posecast {

/// Number of worker threads posecast uses by default: the POSECAST_THREADS environment
/// variable when set to a positive integer, else the hardware concurrency (at least 1).
int DefaultThreadCount();

/// Calls fn(begin, end) on disjoint chunks covering [0, n), using up to `threads` threads
/// (0 = DefaultThreadCount()). Chunks are contiguous and at least `min_chunk` long; fn must
/// only write to data owned by its chunk. Runs inline when one thread suffices.
/// Exceptions thrown by fn are rethrown on the calling thread after all chunks finish (the
/// lowest chunk's first). Chunk c of k covers [n * c / k, n * (c + 1) / k) with
/// k = min(threads, ceil(n / min_chunk)), whichever thread runs it. The chunks run on the calling
/// thread and a persistent pool of DefaultThreadCount() - 1 workers (at least one) started on
/// first use; a ParallelFor called from inside fn runs its chunks one after another on the
/// thread that called it. Safe to call from several threads at once.
void ParallelFor(size_t n, const std::function<void(size_t begin, size_t end)>& fn, int threads = 0,
                 size_t min_chunk = 1);

}  // namespace posecast

#include "posecast/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace posecast {
namespace {

// true on a pool worker and on a caller while it runs chunks: a ParallelFor issued from there
// runs its chunks inline, so a worker never waits on work that only workers could do
thread_local bool t_inside_parallel_for = false;

// set once the pool has been joined at exit: a ParallelFor from a later static destructor runs
// its chunks inline instead of touching the destroyed pool
std::atomic<bool> g_pool_joined{false};

class ScopedInside {
 public:
  ScopedInside() : saved_(t_inside_parallel_for) { t_inside_parallel_for = true; }
  ~ScopedInside() { t_inside_parallel_for = saved_; }
  ScopedInside(const ScopedInside&) = delete;
  ScopedInside& operator=(const ScopedInside&) = delete;

 private:
  bool saved_;
};

// one ParallelFor call: chunk c covers [n * c / chunks, n * (c + 1) / chunks)
struct Job {
  const std::function<void(size_t, size_t)>* fn = nullptr;
  size_t n = 0;
  size_t chunks = 0;
  size_t next = 0;       // first chunk nobody has claimed yet (guarded by the pool mutex)
  size_t remaining = 0;  // chunks not finished yet (guarded by the pool mutex)
  std::vector<std::exception_ptr> errors;

  void Run(size_t c) {
    try {
      (*fn)(n * c / chunks, n * (c + 1) / chunks);
    } catch (...) {
      errors[c] = std::current_exception();
    }
  }
};

// Persistent workers shared by every ParallelFor. The caller of a job claims chunks too, so a
// job finishes even when every worker is busy with another caller's job.
class WorkerPool {
 public:
  explicit WorkerPool(int workers) {
    threads_.reserve(static_cast<size_t>(workers));
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { WorkerLoop(); });
  }

  ~WorkerPool() {
    g_pool_joined = true;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    work_cv_.notify_all();
    for (std::thread& t : threads_) {
      // exit() called from inside a chunk on a worker cannot join that worker
      if (t.get_id() == std::this_thread::get_id())
        t.detach();
      else
        t.join();
    }
  }

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  size_t worker_count() const { return threads_.size(); }

  // Runs every chunk of `job` on the workers and the calling thread; returns when all are done.
  void Execute(Job* job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(job);
    }
    const size_t wake = std::min(job->chunks - 1, threads_.size());
    for (size_t i = 0; i < wake; ++i) work_cv_.notify_one();
    {
      ScopedInside inside;
      for (;;) {
        size_t c;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (job->next == job->chunks) break;
          c = ClaimLocked(job);
        }
        job->Run(c);
        Finish(job);
      }
    }
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [job] { return job->remaining == 0; });
  }

 private:
  // takes the next chunk of `job` and drops the job from the queue once all are claimed
  size_t ClaimLocked(Job* job) {
    const size_t c = job->next++;
    if (job->next == job->chunks) queue_.erase(std::find(queue_.begin(), queue_.end(), job));
    return c;
  }

  void Finish(Job* job) {
    std::lock_guard<std::mutex> lock(mutex_);
    // notify under the lock: the caller may destroy the job as soon as it sees remaining == 0
    if (--job->remaining == 0) done_cv_.notify_all();
  }

  void WorkerLoop() {
    t_inside_parallel_for = true;
    for (;;) {
      Job* job;
      size_t c;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        work_cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (stop_) return;
        job = queue_.front();
        c = ClaimLocked(job);
      }
      job->Run(c);
      Finish(job);
    }
  }

  std::mutex mutex_;
  std::condition_variable work_cv_;
  std::condition_variable done_cv_;
  std::deque<Job*> queue_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

// created on first use and joined by its destructor at exit; the calling thread is one of the
// DefaultThreadCount() threads, so the pool holds one fewer (but at least one)
WorkerPool& Pool() {
  static WorkerPool pool(std::max(1, DefaultThreadCount() - 1));
  return pool;
}

}  // namespace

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
  Job job;
  job.fn = &fn;
  job.n = n;
  job.chunks = chunks;
  job.remaining = chunks;
  job.errors.resize(chunks);
  if (t_inside_parallel_for || g_pool_joined) {
    // nested call: the same chunks, one after another on this thread
    for (size_t c = 0; c < chunks; ++c) job.Run(c);
  } else {
    Pool().Execute(&job);
  }
  for (const std::exception_ptr& e : job.errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace posecast

#include "write_pipeline.h"

#include <chrono>
#include <exception>

namespace posecast {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

WritePipeline::WritePipeline(int threads, int slots, Runner run) : run_(std::move(run)) {
  POSECAST_CHECK(threads == 0 || threads == 1);
  POSECAST_CHECK(slots >= 1);
  for (int i = 0; i < (threads == 0 ? 1 : slots); ++i) {
    slots_.push_back(std::make_unique<SimulatedFrame>());
    free_.push_back(slots_.back().get());
  }
  if (threads == 1) thread_ = std::thread([this] { Loop(); });
}

WritePipeline::~WritePipeline() { (void)Finish(); }

void WritePipeline::Run(WriteJob& job) {
  Status status = Status::Ok();
  bool skip;
  {
    std::lock_guard<std::mutex> lock(mu_);
    skip = failed_;
  }
  if (!skip) {
    // an exception must not escape the writer thread: it becomes the run's error
    try {
      status = run_(job);
    } catch (const std::exception& e) {
      status = InternalError(std::string("writing frames: ") + e.what());
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (!status.ok() && !failed_) {
    failed_ = true;
    error_ = status;
  }
  if (job.data) free_.push_back(job.data);
  space_.notify_all();
}

void WritePipeline::Loop() {
  for (;;) {
    WriteJob job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing and drained
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    Run(job);
  }
}

SimulatedFrame* WritePipeline::Acquire(double* waited_s) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mu_);
  space_.wait(lock, [this] { return failed_ || !free_.empty(); });
  if (waited_s) *waited_s += Since(t0);
  if (failed_) return nullptr;
  SimulatedFrame* slot = free_.back();
  free_.pop_back();
  return slot;
}

Status WritePipeline::Submit(WriteJob job) {
  if (!thread_.joinable()) {
    Run(job);
  } else {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.push_back(std::move(job));
    work_.notify_one();
  }
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

Status WritePipeline::Finish(double* waited_s) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!finished_) {
    finished_ = true;
    if (thread_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        closing_ = true;
        work_.notify_one();
      }
      thread_.join();
    }
  }
  if (waited_s) *waited_s += Since(t0);
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

}  // namespace posecast

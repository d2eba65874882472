// The queue between generate's rendering and its writing: the caller renders frame n + 1 into a
// free slot while one writer thread writes frame n. Jobs run in the order they were submitted,
// on one thread, so the files get the same bytes in the same order as when every job runs on
// the caller's thread (threads = 0, the serial mode).
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

/// One step of the writing: open a sequence, write one frame, finish a sequence.
struct WriteJob {
  enum class Kind { kBegin, kFrame, kFinish };
  Kind kind = Kind::kFrame;
  int sequence = 0;
  int frame = 0;
  /// kFrame: the frame goes to the sequence folder (not only to the ITOP pair).
  bool write_files = false;
  /// kBegin: the sequence's writer, handed over to the job runner; frames skipped (on disk).
  std::unique_ptr<SequenceWriter> writer;
  int skipped = 0;
  /// kFrame: a slot from Acquire(), given back when the job has run.
  SimulatedFrame* data = nullptr;
};

/// Runs WriteJobs on a writer thread (or inline), with a bounded pool of frame slots.
class WritePipeline {
 public:
  using Runner = std::function<Status(WriteJob&)>;
  /// threads: 0 = run each job inside Submit(), 1 = one writer thread. slots: frames in flight
  /// (rendered or being written), at least 1; the slots' buffers are reused.
  WritePipeline(int threads, int slots, Runner run);
  /// Finish() if the caller has not.
  ~WritePipeline();
  WritePipeline(const WritePipeline&) = delete;
  WritePipeline& operator=(const WritePipeline&) = delete;

  /// A free slot to render into; waits while every slot is queued or being written. Returns
  /// nullptr once a job has failed (Finish() returns the error). Adds the wait to *waited_s.
  SimulatedFrame* Acquire(double* waited_s);
  /// Queues `job` (or runs it, serially). Returns the first error of any job so far; once there
  /// is one, later jobs are dropped.
  Status Submit(WriteJob job);
  /// Waits until every queued job has run (or been dropped after an error), stops the thread,
  /// and returns the first error. Adds the wait to *waited_s when given.
  Status Finish(double* waited_s = nullptr);

 private:
  void Loop();
  void Run(WriteJob& job);  // runs one job, records its error, gives its slot back

  Runner run_;
  std::vector<std::unique_ptr<SimulatedFrame>> slots_;
  std::mutex mu_;
  std::condition_variable work_, space_;
  std::deque<WriteJob> queue_;
  std::vector<SimulatedFrame*> free_;
  Status error_ = Status::Ok();
  bool failed_ = false, closing_ = false, finished_ = false;
  std::thread thread_;
};

}  // namespace posecast

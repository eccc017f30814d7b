#pragma once
// WorkerPool: runs one task over the indices 0..count-1 on a fixed set of threads (the caller plus
// `threads - 1` workers started at construction), for the batch environment's per-world steps.
//
// Indices are handed out one at a time from an atomic counter, so a slow index (a world rendering a
// depth frame, a robot lying in a heap of contacts) does not hold up the others; which thread runs
// an index must not matter to the task. Run() wakes the workers through a condition variable and
// returns when every index is done. Nothing is allocated after construction and no thread is
// created per Run(). Run() is called by one thread at a time (the owner of the pool).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace burrow::sim::internal {

class WorkerPool {
 public:
  using Task = void (*)(void* context, int index);

  // threads >= 1; 1 runs everything on the caller.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // task(context, i) for every i in [0, count), spread over the threads. Does not allocate.
  void Run(Task task, void* context, int count);

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void WorkerLoop();
  // Takes indices until none are left.
  void Drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;      // workers: a new Run() or shutdown
  std::condition_variable finished_;  // caller: every worker left the current Run()
  std::uint64_t generation_ = 0;      // Run() count, under mutex_
  int busy_workers_ = 0;              // workers still in the current Run(), under mutex_
  bool stopping_ = false;             // under mutex_

  Task task_ = nullptr;
  void* context_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
};

}  // namespace burrow::sim::internal

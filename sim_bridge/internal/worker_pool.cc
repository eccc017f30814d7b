#include "sim_bridge/internal/worker_pool.h"

#include <stdexcept>

namespace burrow::sim::internal {

WorkerPool::WorkerPool(int threads) {
  if (threads < 1) throw std::invalid_argument("WorkerPool: threads must be at least 1");
  workers_.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { WorkerLoop(); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& worker : workers_) worker.join();
}

void WorkerPool::Drain() {
  for (int i = next_.fetch_add(1, std::memory_order_relaxed); i < count_;
       i = next_.fetch_add(1, std::memory_order_relaxed)) {
    task_(context_, i);
  }
}

void WorkerPool::Run(Task task, void* context, int count) {
  if (workers_.empty()) {
    for (int i = 0; i < count; ++i) task(context, i);
    return;
  }
  {
    // The mutex publishes task, context and count to the workers it wakes.
    const std::lock_guard<std::mutex> lock(mutex_);
    task_ = task;
    context_ = context;
    count_ = count;
    next_.store(0, std::memory_order_relaxed);
    busy_workers_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  Drain();
  // Every index is taken; wait until the workers have finished theirs (their writes are then
  // visible to the caller through the mutex).
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [this] { return busy_workers_ == 0; });
}

void WorkerPool::WorkerLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
    }
    Drain();
    bool last = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      last = --busy_workers_ == 0;
    }
    if (last) finished_.notify_one();
  }
}

}  // namespace burrow::sim::internal

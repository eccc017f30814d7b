#pragma once
// SeqLock<T>: single-writer, multi-reader buffer for the newest value of a trivially copyable T.
//
// Memory model: one fixed block inside the object, nothing allocated. The writer (e.g. a DDS
// receive callback) never waits: it bumps a sequence counter to odd, stores the value, bumps it to
// even. A reader (e.g. the real-time loop) copies the value and retries if the counter was odd or
// changed meanwhile, so it never locks and never sees a torn value. The payload is kept as relaxed
// 64-bit atomics so the racing copy is well-defined C++ (Boehm, "Can seqlocks get along with
// programming language memory models?", MSPC 2012); on x86-64 and aarch64 these are plain loads.
//
// Exactly one thread may call Write(); any number may call Read()/version().
// Read() gives up after kMaxReadAttempts overlapping writes instead of spinning forever: on one
// core a SCHED_FIFO reader could otherwise spin on a writer it preempted mid-write.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace burrow::common {

template <typename T>
class SeqLock {
  static_assert(std::is_trivially_copyable<T>::value, "SeqLock needs a trivially copyable T");

 public:
  SeqLock() {
    for (auto& word : words_) word.store(0, std::memory_order_relaxed);
  }
  SeqLock(const SeqLock&) = delete;
  SeqLock& operator=(const SeqLock&) = delete;

  // Stores `value` as the newest one. Writer thread only; never blocks. Real-time safe.
  void Write(const T& value) {
    std::uint64_t staged[kWords] = {};
    std::memcpy(staged, &value, sizeof(T));
    const std::uint64_t seq = sequence_.load(std::memory_order_relaxed);
    sequence_.store(seq + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(staged[i], std::memory_order_relaxed);
    sequence_.store(seq + 2, std::memory_order_release);
  }

  // Copies the newest value into `out` and returns how many writes it reflects. Returns 0 and
  // leaves `out` untouched if nothing was written yet or a write overlapped every attempt (the
  // caller keeps its previous copy and judges staleness by its own timestamps). Any thread;
  // lock-free, bounded. Real-time safe.
  std::uint64_t Read(T* out) const {
    std::uint64_t staged[kWords];
    for (int attempt = 0; attempt < kMaxReadAttempts; ++attempt) {
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before == 0) return 0;
      if (before & 1u) continue;  // a write is in progress
      for (std::size_t i = 0; i < kWords; ++i) staged[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == before) {
        std::memcpy(out, staged, sizeof(T));
        return before / 2;
      }
    }
    return 0;
  }

  // Number of completed writes. Any thread; real-time safe.
  std::uint64_t version() const { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  // A write takes well under a microsecond; this bounds a failed Read() to a few microseconds.
  static constexpr int kMaxReadAttempts = 2000;
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

  std::atomic<std::uint64_t> sequence_{0};
  std::atomic<std::uint64_t> words_[kWords];
};

}  // namespace burrow::common

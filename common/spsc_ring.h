#pragma once
// SpscRing<T, N>: a bounded single-producer single-consumer queue of trivially copyable values.
//
// Memory model: N slots inside the object, nothing allocated. The producer (e.g. the real-time
// loop pushing its cycle record, or a socket thread pushing requests) never blocks: a push into a
// full ring fails and is counted, so the producer keeps its timing and the consumer (the logger)
// learns how much it lost. Indices are free-running; N must be a power of two.
//
// Exactly one thread may call TryPush and one thread TryPop.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace burrow::common {

template <typename T, std::size_t N>
class SpscRing {
  static_assert(std::is_trivially_copyable<T>::value, "SpscRing needs a trivially copyable T");
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");

 public:
  SpscRing() = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer: false (and counted in dropped()) when full. Real-time safe.
  bool TryPush(const T& value) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (N - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer: false when empty. Real-time safe.
  bool TryPop(T* out) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *out = slots_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Values pushed and not yet popped; exact only from the consumer side. Any thread.
  std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  // Pushes refused because the ring was full. Any thread.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  static constexpr std::size_t capacity() { return N; }

 private:
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
  T slots_[N];
};

}  // namespace burrow::common

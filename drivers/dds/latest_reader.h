#pragma once
// LatestReader<Msg>: the newest valid sample of one topic, for the real-time loop.
//
// Memory model: Cyclone calls OnDataAvailable on its receive thread (listener callbacks of one
// reader are serialised by Cyclone, so there is exactly one writer). Each sample is taken into a
// preallocated buffer, checked (validation.h), stamped with the monotonic receive time and stored
// in a SeqLock. The loop's ReadLatest() copies it out without locks or allocation. Rejected
// samples only bump counters; the previous valid sample stays current.
//
// Arrival: every accepted sample also posts a semaphore, so the loop can start its cycle the moment
// a new state arrives (WaitForNewer) instead of sampling an up to one-period-old one.
//
// Reordering: for messages with a tick (LowState), a sample whose tick is not newer than the
// last accepted one is counted out_of_order and dropped — unless it is more than
// kTickRestartWindow behind, which means the publisher restarted, and is accepted.

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>

#include <semaphore.h>
#include <time.h>

#include "common/monotonic_clock.h"
#include "common/seqlock.h"
#include "drivers/dds/counting_reader.h"
#include "drivers/dds/messages.h"
#include "drivers/dds/participant.h"
#include "drivers/dds/validation.h"

namespace burrow::drivers::dds {

// A sample and when it arrived.
template <typename Msg>
struct Stamped {
  Msg msg{};
  std::int64_t receive_ns = 0;  // std::chrono::steady_clock (CLOCK_MONOTONIC) at take time
  std::uint64_t sequence = 0;   // 1 for the first accepted sample, +1 per accepted sample
};

// Ticks are ms; a jump back by more than this is a restarted publisher, not reordering.
inline constexpr std::uint32_t kTickRestartWindow = 1000;

template <typename Msg>
class LatestReader : public internal::CountingReader {
 public:
  LatestReader(const Participant& participant, const char* topic_name, const CheckOptions& options = {})
      : options_(options), topic_(participant.CreateTopic(topic_name, MessageTraits<Msg>::descriptor())) {
    sem_init(&arrivals_, 0, 0);
    Subscribe(participant, topic_, kStreamReaderQos, &scratch_.msg);
  }
  // Deleting the reader first guarantees no callback runs into a destroyed object.
  ~LatestReader() {
    Unsubscribe();
    sem_destroy(&arrivals_);
  }

  // Copies the newest accepted sample; false if none arrived yet or the receive thread is
  // mid-update (rare; keep the previous copy and judge staleness by receive_ns). Real-time safe,
  // lock-free, bounded.
  bool ReadLatest(Stamped<Msg>* out) const { return latest_.Read(out) != 0; }

  // Stamped::sequence of the newest accepted sample (0: none yet). Any thread, real-time safe.
  std::uint64_t version() const { return latest_.version(); }

  // Blocks until a sample newer than `sequence` (Stamped::sequence) has been accepted or the
  // CLOCK_MONOTONIC time `deadline_ns` has passed; true if one has. One waiting thread;
  // real-time safe (a futex wait, no allocation).
  bool WaitForNewer(std::uint64_t sequence, std::int64_t deadline_ns) const {
    while (sem_trywait(&arrivals_) == 0) {
    }  // forget arrivals nobody waited for
    timespec deadline{};
    deadline.tv_sec = deadline_ns / 1000000000LL;
    deadline.tv_nsec = deadline_ns % 1000000000LL;
    while (latest_.version() <= sequence) {
      if (sem_clockwait(&arrivals_, CLOCK_MONOTONIC, &deadline) != 0 && errno == ETIMEDOUT)
        return latest_.version() > sequence;
    }
    return true;
  }

  // Snapshot of the counters. Any thread, real-time safe.
  ReaderCounters counters() const {
    ReaderCounters c = TakenCounters();
    c.accepted = latest_.version();
    c.out_of_order = out_of_order_.load(std::memory_order_relaxed);
    return c;
  }

 private:
  void OnTaken() override {
    scratch_.receive_ns = common::MonotonicNs();
    if (!CountCheck(CheckSample(scratch_.msg, options_))) return;
    std::uint32_t tick = 0;
    if (TickOf(scratch_.msg, &tick)) {
      const std::uint32_t behind = last_tick_ - tick;  // modulo 2^32: small means equal or older
      if (has_tick_ && behind <= kTickRestartWindow) {
        out_of_order_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      has_tick_ = true;
      last_tick_ = tick;
    }
    scratch_.sequence = latest_.version() + 1;
    latest_.Write(scratch_);
    sem_post(&arrivals_);
  }

  CheckOptions options_;
  Entity topic_;
  Stamped<Msg> scratch_;  // receive thread only
  bool has_tick_ = false;
  std::uint32_t last_tick_ = 0;
  common::SeqLock<Stamped<Msg>> latest_;
  mutable sem_t arrivals_;  // posted per accepted sample; WaitForNewer waits on it
  std::atomic<std::uint64_t> out_of_order_{0};
};

}  // namespace burrow::drivers::dds

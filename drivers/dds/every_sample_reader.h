#pragma once
// EverySampleReader<Msg>: every valid sample of one topic, handed to a callback as it arrives — for
// consumers that must see each sample (the evaluation harness's ground truth, tests), where
// LatestReader keeps only the newest for the real-time loop.
//
// Cyclone calls OnDataAvailable on its receive thread (serialised per reader, so one thread at a
// time). Each sample is taken into a scratch sample, checked with the same CheckSample as
// LatestReader (validation.h, or the overload declared next to a type defined elsewhere, e.g.
// sim_bridge/sim_messages.h: found through CheckOptions' namespace) and counted the same way; the
// callback gets the valid ones, oldest first, on that thread, and must not throw. It must copy
// what it keeps: a sequence (a depth frame's data) points into the scratch sample, which Cyclone
// reuses for the next take and this reader frees. No tick ordering (out_of_order stays 0): every
// sample is passed on, repeats included. Not for the real-time loop (the callback is a
// std::function, and its consumer queues).

#include <atomic>
#include <cstdint>
#include <functional>
#include <utility>

#include "drivers/dds/counting_reader.h"
#include "drivers/dds/messages.h"
#include "drivers/dds/participant.h"
#include "drivers/dds/validation.h"

namespace burrow::drivers::dds {

template <typename Msg>
class EverySampleReader : public internal::CountingReader {
 public:
  using OnSample = std::function<void(const Msg&)>;

  // Subscribes with `qos` (its depth is how many samples Cyclone holds for a callback that is
  // still busy); `on_sample` may run before the constructor returns. Configure time; throws DdsError.
  EverySampleReader(const Participant& participant, const char* topic_name, const EndpointQos& qos,
                    OnSample on_sample, const CheckOptions& options = {})
      : options_(options),
        on_sample_(std::move(on_sample)),
        topic_(participant.CreateTopic(topic_name, MessageTraits<Msg>::descriptor())) {
    Subscribe(participant, topic_, qos, &scratch_);
  }
  // Deleting the reader first guarantees no callback runs into a destroyed object.
  ~EverySampleReader() {
    Unsubscribe();
    dds_sample_free(&scratch_, MessageTraits<Msg>::descriptor(), DDS_FREE_CONTENTS);
  }

  // Snapshot of the counters (accepted: samples handed to the callback). Any thread.
  ReaderCounters counters() const {
    ReaderCounters c = TakenCounters();
    c.accepted = accepted_.load(std::memory_order_relaxed);
    return c;
  }

 private:
  void OnTaken() override {
    if (!CountCheck(CheckSample(static_cast<const Msg&>(scratch_), options_))) return;
    accepted_.fetch_add(1, std::memory_order_relaxed);
    on_sample_(scratch_);
  }

  CheckOptions options_;
  OnSample on_sample_;
  Entity topic_;
  Msg scratch_{};  // receive thread only; Cyclone allocates (and reuses) its sequences' buffers
  std::atomic<std::uint64_t> accepted_{0};
};

}  // namespace burrow::drivers::dds

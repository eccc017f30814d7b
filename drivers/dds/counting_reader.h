#pragma once
// What LatestReader and EverySampleReader share: a DDS reader whose listener takes every sample on
// Cyclone's receive thread, and the counters of what it took, rejected and lost.
//
// Cyclone serialises the listener callbacks of one reader, so a derived reader's OnTaken runs on one
// thread at a time. The counters are atomics: any thread may read them while samples arrive.

#include <atomic>
#include <cstdint>

#include "drivers/dds/participant.h"
#include "drivers/dds/validation.h"

namespace burrow::drivers::dds {

struct ReaderCounters {
  std::uint64_t received = 0;      // samples taken from DDS, valid or not
  std::uint64_t accepted = 0;      // passed on: to ReadLatest, or to the callback
  std::uint64_t invalid = 0;       // non-finite, out of range or bad header
  std::uint64_t crc_failures = 0;  // bad CRC
  std::uint64_t out_of_order = 0;  // tick not newer than the last accepted one (LatestReader only)
  std::uint64_t dropped = 0;       // lost or rejected inside DDS (Cyclone's sample lost/rejected status)
};

namespace internal {

class CountingReader {
 public:
  CountingReader(const CountingReader&) = delete;
  CountingReader& operator=(const CountingReader&) = delete;

  // Writers currently matched on this topic (0: nobody publishes it on this domain/interface). Any thread.
  std::uint32_t matched_writers() const { return MatchedWriters(reader_.get()); }

 protected:
  CountingReader() = default;
  ~CountingReader() { Unsubscribe(); }

  // Creates the reader. From then on every valid sample is taken into `sample` (which must outlive
  // the subscription) and OnTaken() is called, possibly before this returns: call it last in the
  // derived constructor. Configure time; throws DdsError.
  void Subscribe(const Participant& participant, const Entity& topic, const EndpointQos& qos, void* sample);
  // Deletes the reader; no callback runs after this returns. The derived destructor's first step,
  // so that no callback reaches a half-destroyed reader.
  void Unsubscribe() { reader_ = Entity(); }

  // A valid sample is in `sample` (received is already counted). Receive thread.
  virtual void OnTaken() = 0;
  // Counts the sample's check as invalid or a CRC failure; true if it is valid.
  bool CountCheck(SampleCheck check);
  // received, invalid, crc_failures and dropped; the derived reader fills in the rest.
  ReaderCounters TakenCounters() const;

 private:
  static void OnDataAvailable(dds_entity_t reader, void* arg);
  static void OnSampleLost(dds_entity_t reader, dds_sample_lost_status_t status, void* arg);
  static void OnSampleRejected(dds_entity_t reader, dds_sample_rejected_status_t status, void* arg);

  void* sample_ = nullptr;
  Entity reader_;
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> invalid_{0};
  std::atomic<std::uint64_t> crc_failures_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace internal
}  // namespace burrow::drivers::dds

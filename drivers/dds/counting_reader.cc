#include "drivers/dds/counting_reader.h"

namespace burrow::drivers::dds::internal {

void CountingReader::Subscribe(const Participant& participant, const Entity& topic, const EndpointQos& qos,
                               void* sample) {
  sample_ = sample;
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_data_available(listener, &CountingReader::OnDataAvailable);
  dds_lset_sample_lost(listener, &CountingReader::OnSampleLost);
  dds_lset_sample_rejected(listener, &CountingReader::OnSampleRejected);
  try {
    reader_ = participant.CreateReader(topic, qos, listener);
  } catch (...) {
    dds_delete_listener(listener);
    throw;
  }
  dds_delete_listener(listener);
}

bool CountingReader::CountCheck(SampleCheck check) {
  if (check == SampleCheck::kValid) return true;
  (check == SampleCheck::kBadCrc ? crc_failures_ : invalid_).fetch_add(1, std::memory_order_relaxed);
  return false;
}

ReaderCounters CountingReader::TakenCounters() const {
  ReaderCounters c;
  c.received = received_.load(std::memory_order_relaxed);
  c.invalid = invalid_.load(std::memory_order_relaxed);
  c.crc_failures = crc_failures_.load(std::memory_order_relaxed);
  c.dropped = dropped_.load(std::memory_order_relaxed);
  return c;
}

void CountingReader::OnDataAvailable(dds_entity_t reader, void* arg) {
  auto* self = static_cast<CountingReader*>(arg);
  void* samples[1] = {self->sample_};
  dds_sample_info_t info[1];
  while (dds_take(reader, samples, info, 1, 1) > 0) {
    if (!info[0].valid_data) continue;  // a writer's dispose/unregister: no data
    self->received_.fetch_add(1, std::memory_order_relaxed);
    self->OnTaken();
  }
}

void CountingReader::OnSampleLost(dds_entity_t, const dds_sample_lost_status_t status, void* arg) {
  static_cast<CountingReader*>(arg)->dropped_.fetch_add(status.total_count_change, std::memory_order_relaxed);
}

void CountingReader::OnSampleRejected(dds_entity_t, const dds_sample_rejected_status_t status, void* arg) {
  static_cast<CountingReader*>(arg)->dropped_.fetch_add(status.total_count_change, std::memory_order_relaxed);
}

}  // namespace burrow::drivers::dds::internal

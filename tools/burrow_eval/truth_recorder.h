#pragma once
// TruthRecorder: every burrow/sim/truth sample of one DDS domain, queued for the trial thread.
// Cyclone's receive thread converts each sample and appends it under a mutex; the trial thread
// takes the queue. Not for the real-time path (the harness has none). Create it before the
// simulator starts so that no sample is missed during discovery.

#include <mutex>
#include <vector>

#include "drivers/dds/participant.h"
#include "tools/burrow_eval/judge.h"

namespace burrow::eval {

class TruthRecorder {
 public:
  // Joins `config`'s domain; throws drivers::dds::DdsError.
  explicit TruthRecorder(const drivers::dds::ParticipantConfig& config);
  ~TruthRecorder();
  TruthRecorder(const TruthRecorder&) = delete;
  TruthRecorder& operator=(const TruthRecorder&) = delete;

  // The samples received since the last call, oldest first.
  std::vector<TruthSample> Take();

 private:
  static void OnDataAvailable(dds_entity_t reader, void* arg);

  drivers::dds::Participant participant_;
  drivers::dds::Entity topic_;
  drivers::dds::Entity reader_;
  std::mutex mutex_;
  std::vector<TruthSample> queue_;
};

}  // namespace burrow::eval

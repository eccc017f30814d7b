#pragma once
// PrivilegedFeed: burrow-sim's privileged observation (burrow/sim/privileged) for a
// simulation-only bundle such as the pipe teacher (policy/privileged.h).
//
// Cyclone's receive thread keeps the newest valid sample (drivers/dds/latest_reader.h: non-finite
// or out-of-range samples are counted and dropped); the loop copies it into the policy's
// privileged input. A sample whose height-scan grid is not the one the bundle was trained with is
// never used (counted as grid_mismatches), so a simulator with another grid shows up as stale
// privileged input, and at start-up as an error naming both grids (WaitFirstSample).

#include <cstdint>
#include <string>

#include "drivers/dds/latest_reader.h"
#include "policy/privileged.h"

namespace burrow::controller {

class PrivilegedFeed {
 public:
  // Subscribes on `participant`; `spec` (the bundle's privileged: block) must outlive the feed.
  // Throws drivers::dds::DdsError. Not real-time.
  PrivilegedFeed(const drivers::dds::Participant& participant, const policy::PrivilegedSpec& spec);

  // Waits up to `timeout_s` for the first sample; throws std::runtime_error naming the topic if none
  // arrives (a real robot has no simulator) or the grids differ. Not real-time.
  void WaitFirstSample(double timeout_s) const;

  // The newest accepted sample (Stamped sequence), 0 if none yet. Real-time safe.
  std::uint64_t version() const { return reader_.version(); }
  // Copies the newest sample into `input` and its monotonic receive time into `receive_ns`; false
  // (and `input` untouched) if there is none yet or its grid is not the bundle's. Real-time safe.
  bool Read(policy::PrivilegedInput* input, std::int64_t* receive_ns);

  std::uint64_t grid_mismatches() const { return grid_mismatches_; }
  drivers::dds::ReaderCounters counters() const { return reader_.counters(); }

 private:
  const policy::PrivilegedSpec& spec_;
  drivers::dds::LatestReader<drivers::dds::PrivilegedState> reader_;
  drivers::dds::Stamped<drivers::dds::PrivilegedState> sample_;
  std::uint64_t grid_mismatches_ = 0;
};

// Whether `message`'s grid is `spec`'s (float32 on the wire: within 1e-6 m); if not and `why` is
// given, a description naming both.
bool SameScanGrid(const drivers::dds::PrivilegedState& message, const policy::PrivilegedSpec& spec,
                  std::string* why = nullptr);

}  // namespace burrow::controller

#include "drivers/input/gamepad.h"

#include <chrono>

namespace burrow::drivers::input {

// steady_clock is CLOCK_MONOTONIC on Linux, the clock dds::LatestReader stamps samples with.
std::int64_t MonotonicNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace burrow::drivers::input

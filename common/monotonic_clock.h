#pragma once
// The one clock burrow stamps and compares times with: CLOCK_MONOTONIC in nanoseconds (what
// std::chrono::steady_clock reads on Linux). DDS receive times, joystick states, control cycles and
// the simulator's pacing all use it, so ages computed across threads and processes agree.
// Real-time safe (a vDSO call, no allocation).

#include <cerrno>
#include <cstdint>

#include <time.h>

namespace burrow::common {

inline std::int64_t MonotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000LL + now.tv_nsec;
}

// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (no drift from relative sleeps).
inline void SleepUntilMonotonicNs(std::int64_t deadline_ns) {
  timespec t{};
  t.tv_sec = deadline_ns / 1000000000LL;
  t.tv_nsec = deadline_ns % 1000000000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace burrow::common

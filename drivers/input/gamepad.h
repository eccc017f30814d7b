#pragma once
// GamepadState and GamepadSource: what every joystick driver hands the real-time loop.
//
// Memory model: each source owns one receive thread or DDS callback (the single writer) that
// stores its newest GamepadState in a common::SeqLock; Read() copies it out without locks or
// allocation, so the 50 Hz loop may call it every cycle. Sources are created at configure time
// (they may open devices, start threads and throw) and are neither copyable nor movable.
//
// Every source reports in the Go2 remote's conventions, so command shaping and button combos are
// written once: sticks in [-1, 1] with right and up positive (notes go2_dds_interface.md §1.6:
// unitree_mujoco maps ly = -axis1, i.e. stick up gives ly > 0), buttons in the 16-bit layout of
// wireless_remote bytes 2..3 (same notes, §1.5-1.6). Gamepad profiles map their codes onto it.

#include <cstdint>

#include "common/monotonic_clock.h"  // the clock of GamepadState::receive_ns

namespace burrow::drivers::input {

// Bits of GamepadState::buttons (bit i of the little-endian uint16 in wireless_remote[2..3]).
enum Button : std::uint16_t {
  kButtonR1 = 1u << 0,
  kButtonL1 = 1u << 1,
  kButtonStart = 1u << 2,
  kButtonSelect = 1u << 3,
  kButtonR2 = 1u << 4,
  kButtonL2 = 1u << 5,
  kButtonF1 = 1u << 6,
  kButtonF2 = 1u << 7,
  kButtonA = 1u << 8,
  kButtonB = 1u << 9,
  kButtonX = 1u << 10,
  kButtonY = 1u << 11,
  kButtonUp = 1u << 12,
  kButtonRight = 1u << 13,
  kButtonDown = 1u << 14,
  kButtonLeft = 1u << 15,
};

struct GamepadState {
  float lx = 0.0f;            // left stick, right positive, [-1, 1]
  float ly = 0.0f;            // left stick, up positive, [-1, 1]
  float rx = 0.0f;            // right stick, right positive, [-1, 1]
  float ry = 0.0f;            // right stick, up positive, [-1, 1]
  std::uint16_t buttons = 0;  // Button bits
  // False while the source knows its input is not live: device unplugged, a wireless pad that
  // went silent while its axes were deflected, a closed terminal. The values are then meaningless.
  bool active = false;
  std::int64_t receive_ns = 0;  // CLOCK_MONOTONIC when the source last vouched for this state
  std::uint64_t sequence = 0;   // 0: nothing received yet; +1 per update
};

class GamepadSource {
 public:
  GamepadSource() = default;
  GamepadSource(const GamepadSource&) = delete;
  GamepadSource& operator=(const GamepadSource&) = delete;
  virtual ~GamepadSource() = default;

  // Copies the newest state; false (and *out untouched) if none yet or a write overlapped every
  // attempt. Real-time safe: lock-free, bounded, no allocation.
  virtual bool Read(GamepadState* out) const = 0;
};

}  // namespace burrow::drivers::input

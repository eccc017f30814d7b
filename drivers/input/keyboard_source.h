#pragma once
// KeyboardSource: drive the simulated robot from a terminal.
//
// The terminal goes into non-canonical, no-echo mode (signals stay on, so Ctrl-C still reaches
// the controller) and is restored by the destructor. A reader thread turns keys into a
// GamepadState in the remote's conventions, so shaping and combos are the same as for a pad:
//   w / s   left stick up / down by kStep (vx)      a / d   left stick left / right (vy)
//   q / e   right stick left / right (turn left / right)      x   all sticks to centre
//   space   e-stop (L2 + B; also centres the sticks)
//   u stand up (L2 + A)   g walk (Start)   h stand (L2 + Y)   l lie down (L2 + X)
//   p passive (L2 + Select)
// A key has no release on a terminal, so its buttons are held kPressHoldMs: several control
// cycles, so the loop cannot miss the press and sees one edge. The state is republished every
// kHeartbeatMs; a terminal that closes (read error or end of file) reads as inactive.

#include <atomic>
#include <cstdint>
#include <thread>

#include <termios.h>

#include "common/seqlock.h"
#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {

class KeyboardSource final : public GamepadSource {
 public:
  // Takes over the terminal `fd` (not owned, e.g. STDIN_FILENO). Throws std::runtime_error if it
  // is not a terminal.
  explicit KeyboardSource(int fd);
  ~KeyboardSource() override;

  bool Read(GamepadState* out) const override;

  static constexpr float kStep = 0.1f;  // stick travel per key press (rl_sar's keyboard step)
  static constexpr int kPressHoldMs = 150;
  static constexpr int kHeartbeatMs = 10;

 private:
  void Run();
  void HandleKey(char key, std::int64_t now_ns);

  const int fd_;
  termios saved_{};
  GamepadState state_;              // reader thread only
  std::int64_t release_at_ns_ = 0;  // when the held buttons go up
  std::uint64_t sequence_ = 0;
  common::SeqLock<GamepadState> latest_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts after everything above is constructed
};

}  // namespace burrow::drivers::input

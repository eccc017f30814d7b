#pragma once
// CommandShaper: a GamepadState -> the policy's body velocity command, once per control cycle.
//
// Per axis: deadzone with rescale (|s| <= d -> 0, else (|s| - d) / (1 - d), so the output is
// continuous), expo ((1 - e) s + e s^3: fine control near centre, full range kept), scaling to the
// policy's trained command range (stick +1 -> max, -1 -> min, so asymmetric ranges keep zero at
// centre), then a per-cycle rate limit (max acceleration * period). Sticks follow the Unitree
// deploy convention vx = ly, vy = -lx, wz = -rx (notes go2_dds_interface.md §1.6).
//
// Heading hold (optional): blind policies drift in yaw when told to go straight, which in a pipe
// means the wall. While the yaw stick is centred, wz = clamp(k * wrap(yaw_ref - yaw), +-max) on
// the IMU yaw; yaw_ref is latched on the first centred cycle and dropped when the stick moves
// (or the yaw is not finite).
//
// Loss: an inactive source, one never heard from, or a state older than the timeout gives a
// zero command at once (not ramped) and resets the rate limiter and the heading reference, so
// the command ramps up again from zero when input returns. With the dead-man option, a released
// dead-man button (R1) does the same.
//
// Everything is fixed at construction; Shape() does no allocation, locking or I/O.

#include <cstdint>

#include "common/robot_state.h"
#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {

struct CommandRange {
  double min = -1.0;  // command at stick -1; must be <= 0
  double max = 1.0;   // command at stick +1; must be >= 0
};

struct ShaperConfig {
  CommandRange vx{-1.0, 1.0};  // m/s, from the policy bundle
  CommandRange vy{-1.0, 1.0};  // m/s
  CommandRange wz{-1.0, 1.0};  // rad/s
  double period_s = 0.02;      // control period, s (the rate limit is per Shape() call)
  double deadzone = 0.1;       // fraction of stick travel, [0, 0.9]
  double expo = 0.0;           // 0 linear .. 1 cubic
  double max_accel_vx = 1.0;   // m/s^2; 0 disables the limit
  double max_accel_vy = 1.0;   // m/s^2; 0 disables the limit
  double max_accel_wz = 2.0;   // rad/s^2; 0 disables the limit
  bool heading_hold = false;
  double heading_gain = 1.0;      // wz per rad of heading error, 1/s
  double heading_max_rate = 0.5;  // |wz| from heading hold, rad/s (also within the wz range)
  bool deadman = false;           // zero command unless kDeadmanButton is held
  double timeout_s = 0.1;         // state older than this -> zero command, s
};

// The stick deflection in [-1, 1] that the shaping of `config` (deadzone, expo, `range`) turns
// into `command` (clamped to the range): the exact inverse of what Shape does to one stick, for a
// driver that wants a given command through the joystick path (burrow-sim's remote operator).
double CommandToStick(double command, const CommandRange& range, double deadzone, double expo);

// The dead-man button in the Go2 layout (R1 on the remote, RB / R1 on gamepads).
inline constexpr std::uint16_t kDeadmanButton = kButtonR1;

enum class CommandStatus : std::uint8_t {
  kLive,             // command from the sticks
  kNoInput,          // nothing received yet
  kInactive,         // the source reports its input is not live
  kStale,            // newest state older than timeout_s
  kDeadmanReleased,  // dead-man option on and the button is up
};
const char* ToString(CommandStatus status);

class CommandShaper {
 public:
  // Throws std::invalid_argument naming the bad field.
  explicit CommandShaper(const ShaperConfig& config);

  // Shapes `pad` read at `now_ns` (MonotonicNowNs clock) with the IMU yaw `yaw_rad` (used only by
  // heading hold) into *out. Anything but kLive leaves *out zero. Real-time safe.
  CommandStatus Shape(const GamepadState& pad, std::int64_t now_ns, double yaw_rad,
                      common::VelocityCommand* out);

  // Back to rest: zero command memory, no heading reference (e.g. on entering Walk). Real-time safe.
  void Reset();

  const ShaperConfig& config() const { return config_; }

 private:
  double StickToCommand(float stick, const CommandRange& range) const;

  ShaperConfig config_;
  std::int64_t timeout_ns_;
  common::VelocityCommand last_;  // output of the previous cycle
  bool heading_latched_ = false;
  double heading_ref_ = 0.0;  // rad
};

}  // namespace burrow::drivers::input

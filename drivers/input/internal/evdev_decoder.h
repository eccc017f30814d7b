#pragma once
// EvdevDecoder: Linux input_event frames of one gamepad -> GamepadState, under a mapping profile.
// Pure (no I/O), so tests can feed it any event stream; used by EvdevGamepadSource's reader
// thread only.
//
// Events between two SYN_REPORTs form one frame and are applied together. SYN_DROPPED (the
// kernel's queue overflowed) discards everything up to the next SYN_REPORT and asks the owner to
// resync from the device (EVIOCGKEY / EVIOCGABS), as libevdev documents. Axes start at zero and
// change only through events, never from the values reported at open: a Logitech F710 has been
// seen reporting 0.99 on every axis until first moved (notes realtime_camera_joystick.md D.1).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include <linux/input.h>

#include "drivers/input/gamepad.h"

namespace burrow::drivers::input::internal {

struct KeyBinding {
  std::uint16_t code;    // EV_KEY code (BTN_*)
  std::uint16_t button;  // Button bit
};

struct EvdevProfile {
  const char* name;
  const KeyBinding* keys;  // profile-specific codes, checked before the shared ones
  std::size_t num_keys;
};

// The built-in profiles (docs/joystick.md): "xbox", "playstation", "f710"; nullptr if unknown.
const EvdevProfile* FindEvdevProfile(const std::string& name);
// Names of the built-in profiles, comma separated, for error messages.
const char* EvdevProfileNames();

using AbsRanges = std::array<input_absinfo, ABS_CNT>;

// Key codes and absolute axes the decoder reads (for resync and capability checks).
bool IsMappedKey(const EvdevProfile& profile, std::uint16_t code);
extern const std::uint16_t kMappedAbsCodes[];
extern const std::size_t kNumMappedAbsCodes;

class EvdevDecoder {
 public:
  EvdevDecoder(const EvdevProfile& profile, const AbsRanges& ranges);

  // Applies one event; true when it completed a frame (state() then reflects it).
  bool Feed(const input_event& event);
  // True after a SYN_DROPPED frame: call Resync*() / Clear() before trusting state() again.
  bool resync_needed() const { return resync_needed_; }
  // Sets one key or axis from the device's current state (resync), then CommitResync().
  void SetKey(std::uint16_t code, bool pressed);
  void SetAbs(std::uint16_t code, std::int32_t value);
  void CommitResync();
  // Forgets everything (no resync possible): sticks centred, buttons up.
  void Clear();

  // Sticks and buttons of the last complete frame (time, sequence, active are the owner's).
  const GamepadState& state() const { return committed_; }
  // Some stick is away from centre by more than kDeflected.
  bool AnyStickDeflected() const;

  static constexpr float kDeflected = 0.05f;

 private:
  void Apply(const input_event& event);
  float Normalised(std::uint16_t code, std::int32_t value) const;
  void SetButton(std::uint16_t bit, bool pressed);

  const EvdevProfile* profile_;
  AbsRanges ranges_;
  GamepadState pending_;
  GamepadState committed_;
  bool dropping_ = false;
  bool resync_needed_ = false;
};

}  // namespace burrow::drivers::input::internal

#include "drivers/input/internal/evdev_decoder.h"

#include <cmath>

namespace burrow::drivers::input::internal {
namespace {

// Codes every profile shares: the kernel gamepad spec (Documentation/input/gamepad.rst) positions,
// which xpad (Xbox, F710 in X mode) and the Sony drivers follow (notes realtime_camera_joystick.md
// D.1). xpad's wireless receiver reports the d-pad as BTN_TRIGGER_HAPPY1..4 (left, right, up, down).
constexpr KeyBinding kSharedKeys[] = {
    {BTN_SOUTH, kButtonA},
    {BTN_EAST, kButtonB},
    {BTN_TL, kButtonL1},
    {BTN_TR, kButtonR1},
    {BTN_TL2, kButtonL2},  // digital triggers (PlayStation; xpad with triggers mapped to buttons)
    {BTN_TR2, kButtonR2},
    {BTN_SELECT, kButtonSelect},  // Back / Share
    {BTN_START, kButtonStart},    // Start / Options
    {BTN_MODE, kButtonF1},        // Guide / PS
    {BTN_DPAD_UP, kButtonUp},
    {BTN_DPAD_DOWN, kButtonDown},
    {BTN_DPAD_LEFT, kButtonLeft},
    {BTN_DPAD_RIGHT, kButtonRight},
    {BTN_TRIGGER_HAPPY1, kButtonLeft},
    {BTN_TRIGGER_HAPPY2, kButtonRight},
    {BTN_TRIGGER_HAPPY3, kButtonUp},
    {BTN_TRIGGER_HAPPY4, kButtonDown},
};

// 0x133 and 0x134 are where the drivers disagree: xpad reports the Xbox "X" (west) button as BTN_X
// = 0x133 and "Y" (north) as BTN_Y = 0x134, while the Sony drivers report Triangle (north) as
// BTN_NORTH = 0x133 and Square (west) as BTN_WEST = 0x134. Both map by position onto the remote.
constexpr KeyBinding kXpadKeys[] = {{BTN_X, kButtonX}, {BTN_Y, kButtonY}};
constexpr KeyBinding kSonyKeys[] = {{BTN_NORTH, kButtonY}, {BTN_WEST, kButtonX}};

constexpr EvdevProfile kProfiles[] = {
    {"xbox", kXpadKeys, sizeof(kXpadKeys) / sizeof(kXpadKeys[0])},
    {"playstation", kSonyKeys, sizeof(kSonyKeys) / sizeof(kSonyKeys[0])},
    // The F710 with its back switch on X is an xpad device; in D mode it has no BTN_SOUTH and is
    // not found as a gamepad.
    {"f710", kXpadKeys, sizeof(kXpadKeys) / sizeof(kXpadKeys[0])},
};

// Analog triggers count as pressed beyond half travel.
constexpr float kTriggerPressed = 0.5f;

const KeyBinding* FindKey(const EvdevProfile& profile, std::uint16_t code) {
  for (std::size_t i = 0; i < profile.num_keys; ++i) {
    if (profile.keys[i].code == code) return &profile.keys[i];
  }
  for (const KeyBinding& k : kSharedKeys) {
    if (k.code == code) return &k;
  }
  return nullptr;
}

}  // namespace

const std::uint16_t kMappedAbsCodes[] = {ABS_X, ABS_Y, ABS_RX, ABS_RY, ABS_Z, ABS_RZ, ABS_HAT0X, ABS_HAT0Y};
const std::size_t kNumMappedAbsCodes = sizeof(kMappedAbsCodes) / sizeof(kMappedAbsCodes[0]);

const EvdevProfile* FindEvdevProfile(const std::string& name) {
  for (const EvdevProfile& p : kProfiles) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

const char* EvdevProfileNames() { return "xbox, playstation, f710"; }

bool IsMappedKey(const EvdevProfile& profile, std::uint16_t code) {
  return FindKey(profile, code) != nullptr;
}

EvdevDecoder::EvdevDecoder(const EvdevProfile& profile, const AbsRanges& ranges)
    : profile_(&profile), ranges_(ranges) {}

float EvdevDecoder::Normalised(std::uint16_t code, std::int32_t value) const {
  const input_absinfo& r = ranges_[code];
  if (r.maximum <= r.minimum) return 0.0f;  // an axis the device did not describe
  const double centre = 0.5 * (static_cast<double>(r.minimum) + r.maximum);
  const double half = 0.5 * (static_cast<double>(r.maximum) - r.minimum);
  const double v = (value - centre) / half;
  return static_cast<float>(v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v));
}

void EvdevDecoder::SetButton(std::uint16_t bit, bool pressed) {
  pending_.buttons =
      static_cast<std::uint16_t>(pressed ? (pending_.buttons | bit) : (pending_.buttons & ~bit));
}

void EvdevDecoder::Apply(const input_event& event) {
  if (event.type == EV_KEY) {
    SetKey(event.code, event.value != 0);  // 2 = autorepeat, still pressed
  } else if (event.type == EV_ABS && event.code < ABS_CNT) {
    SetAbs(event.code, event.value);
  }
}

void EvdevDecoder::SetKey(std::uint16_t code, bool pressed) {
  if (const KeyBinding* k = FindKey(*profile_, code)) SetButton(k->button, pressed);
}

void EvdevDecoder::SetAbs(std::uint16_t code, std::int32_t value) {
  // The kernel spec: negative is left / up, so the vertical axes are negated to make up positive.
  switch (code) {
    case ABS_X:
      pending_.lx = Normalised(code, value);
      break;
    case ABS_Y:
      pending_.ly = -Normalised(code, value);
      break;
    case ABS_RX:
      pending_.rx = Normalised(code, value);
      break;
    case ABS_RY:
      pending_.ry = -Normalised(code, value);
      break;
    // Triggers rest at the minimum ("ABS trigger values start at 0").
    case ABS_Z:
      SetButton(kButtonL2, 0.5f * (Normalised(code, value) + 1.0f) > kTriggerPressed);
      break;
    case ABS_RZ:
      SetButton(kButtonR2, 0.5f * (Normalised(code, value) + 1.0f) > kTriggerPressed);
      break;
    case ABS_HAT0X:
      SetButton(kButtonLeft, value < 0);
      SetButton(kButtonRight, value > 0);
      break;
    case ABS_HAT0Y:
      SetButton(kButtonUp, value < 0);
      SetButton(kButtonDown, value > 0);
      break;
    default:
      break;
  }
}

bool EvdevDecoder::Feed(const input_event& event) {
  if (event.type == EV_SYN && event.code == SYN_DROPPED) {
    dropping_ = true;
    pending_ = committed_;
    return false;
  }
  if (event.type == EV_SYN && event.code == SYN_REPORT) {
    if (dropping_) {
      dropping_ = false;
      resync_needed_ = true;
      return false;
    }
    committed_ = pending_;
    return true;
  }
  if (!dropping_) Apply(event);
  return false;
}

void EvdevDecoder::CommitResync() {
  committed_ = pending_;
  resync_needed_ = false;
}

void EvdevDecoder::Clear() {
  pending_ = GamepadState{};
  CommitResync();
}

bool EvdevDecoder::AnyStickDeflected() const {
  return std::fabs(committed_.lx) > kDeflected || std::fabs(committed_.ly) > kDeflected ||
         std::fabs(committed_.rx) > kDeflected || std::fabs(committed_.ry) > kDeflected;
}

}  // namespace burrow::drivers::input::internal

#pragma once
// Plausibility checks applied to every received sample before anyone may use it.
//
// A sample that fails is counted by the reader and never handed out as valid (notes §8: wrong CRC,
// NaN and garbage have all reached controllers in the wild). Checks look only at what the policy
// and safety layer consume; unused motor slots 12..19 are ignored. Real-time safe, no allocation.

#include <cstdint>

#include "drivers/dds/messages.h"

namespace burrow::drivers::dds {

enum class SampleCheck : std::uint8_t {
  kValid,
  kBadCrc,      // crc field differs from the CRC of the C image
  kNonFinite,   // NaN or infinity in a field that is read
  kOutOfRange,  // physically impossible value (|q| > kMaxPlausibleJointAngle, stick > 1, ...)
  kBadHeader,   // LowCmd head/level_flag not FE EF / FF
};

// Any |q| beyond this is a corrupt sample, not a pose (joint ranges are within +-4.6 rad).
inline constexpr float kMaxPlausibleJointAngle = 100.0f;  // rad

struct CheckOptions {
  // unitree_mujoco's Python simulator publishes LowState without CRC (notes §5), so it can be
  // turned off for simulation. LowCmd CRC is always checked.
  bool verify_crc = true;
};

SampleCheck CheckSample(const LowState& state, const CheckOptions& options);
SampleCheck CheckSample(const LowCmd& cmd, const CheckOptions& options);
SampleCheck CheckSample(const WirelessController& remote, const CheckOptions& options);
SampleCheck CheckSample(const SportModeState& sport, const CheckOptions& options);
// Grid sizes within the message's arrays and every used value finite.
SampleCheck CheckSample(const PrivilegedState& privileged, const CheckOptions& options);

// The publisher's tick, for messages that carry one; used to detect reordering.
inline bool TickOf(const LowState& state, std::uint32_t* tick) {
  *tick = state.tick;
  return true;
}
inline bool TickOf(const PrivilegedState& privileged, std::uint32_t* tick) {
  *tick = privileged.tick;
  return true;
}
template <typename Msg>
bool TickOf(const Msg&, std::uint32_t*) {
  return false;
}

}  // namespace burrow::drivers::dds

#pragma once
// The Unitree Go2 remote: decoding and the DDS source.
//
// The remote reaches the controller two ways (notes go2_dds_interface.md §1.5-1.6): as the
// WirelessController_ message on rt/wirelesscontroller (lx, ly, rx, ry, keys) and as the 40
// wireless_remote bytes inside every LowState_ (buttons at bytes 2..3, floats lx, rx, ry, L2, ly
// at bytes 4, 8, 12, 16, 20 — note the order). Both already use the GamepadState conventions.
// A switched-off remote reads all zero, which gives a zero command, not a loss.

#include <cstdint>
#include <memory>

#include "drivers/dds/latest_reader.h"
#include "drivers/dds/messages.h"
#include "drivers/input/gamepad.h"

namespace burrow::drivers::input {

inline constexpr int kWirelessRemoteBytes = 40;

// Decodes sticks and buttons of LowState_::wireless_remote into *out (time, sequence and active
// are left to the caller). False, *out untouched, if a stick is non-finite or beyond [-1, 1].
// Real-time safe.
bool DecodeWirelessRemote(const std::uint8_t (&bytes)[kWirelessRemoteBytes], GamepadState* out);

// Same for a WirelessController_ message. Real-time safe.
bool DecodeWirelessController(const dds::WirelessController& msg, GamepadState* out);

// The Go2 remote as a GamepadSource, from rt/wirelesscontroller (its own DDS reader) or from the
// wireless_remote bytes of the LowState reader the controller already has. DDS delivers samples
// on Cyclone's receive thread into the reader's SeqLock; Read() decodes the newest one.
class Go2RemoteSource final : public GamepadSource {
 public:
  // Subscribes to rt/wirelesscontroller. Configure time; throws dds::DdsError.
  explicit Go2RemoteSource(const dds::Participant& participant);
  // Decodes LowState::wireless_remote of `lowstate`, which must outlive this source.
  explicit Go2RemoteSource(const dds::LatestReader<dds::LowState>& lowstate);

  bool Read(GamepadState* out) const override;

 private:
  std::unique_ptr<dds::LatestReader<dds::WirelessController>> controller_;
  const dds::LatestReader<dds::LowState>* lowstate_ = nullptr;
};

}  // namespace burrow::drivers::input

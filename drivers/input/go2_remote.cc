#include "drivers/input/go2_remote.h"

#include <cmath>
#include <cstring>

namespace burrow::drivers::input {
namespace {

// Byte offsets inside wireless_remote (notes go2_dds_interface.md §1.6).
constexpr int kButtonsOffset = 2;
constexpr int kLxOffset = 4;
constexpr int kRxOffset = 8;
constexpr int kRyOffset = 12;
constexpr int kLyOffset = 20;

// The robot is little-endian; assemble explicitly so the decoder does not depend on the host.
std::uint32_t LittleEndian32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

float FloatAt(const std::uint8_t (&bytes)[kWirelessRemoteBytes], int offset) {
  const std::uint32_t bits = LittleEndian32(bytes + offset);
  float value;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

// Sticks are normalised to [-1, 1]; allow float rounding only.
bool ValidStick(float v) { return std::isfinite(v) && std::fabs(v) <= 1.001f; }

float Clamp1(float v) { return v > 1.0f ? 1.0f : (v < -1.0f ? -1.0f : v); }

bool Store(float lx, float ly, float rx, float ry, std::uint16_t buttons, GamepadState* out) {
  if (!ValidStick(lx) || !ValidStick(ly) || !ValidStick(rx) || !ValidStick(ry)) return false;
  out->lx = Clamp1(lx);
  out->ly = Clamp1(ly);
  out->rx = Clamp1(rx);
  out->ry = Clamp1(ry);
  out->buttons = buttons;
  return true;
}

}  // namespace

bool DecodeWirelessRemote(const std::uint8_t (&bytes)[kWirelessRemoteBytes], GamepadState* out) {
  const auto buttons = static_cast<std::uint16_t>(bytes[kButtonsOffset] | bytes[kButtonsOffset + 1] << 8);
  return Store(FloatAt(bytes, kLxOffset), FloatAt(bytes, kLyOffset), FloatAt(bytes, kRxOffset),
               FloatAt(bytes, kRyOffset), buttons, out);
}

bool DecodeWirelessController(const dds::WirelessController& msg, GamepadState* out) {
  return Store(msg.lx, msg.ly, msg.rx, msg.ry, msg.keys, out);
}

Go2RemoteSource::Go2RemoteSource(const dds::Participant& participant)
    : controller_(std::make_unique<dds::LatestReader<dds::WirelessController>>(
          participant, dds::kTopicWirelessController)) {}

Go2RemoteSource::Go2RemoteSource(const dds::LatestReader<dds::LowState>& lowstate) : lowstate_(&lowstate) {}

bool Go2RemoteSource::Read(GamepadState* out) const {
  GamepadState decoded;
  if (controller_) {
    dds::Stamped<dds::WirelessController> sample;
    if (!controller_->ReadLatest(&sample) || !DecodeWirelessController(sample.msg, &decoded)) return false;
    decoded.receive_ns = sample.receive_ns;
    decoded.sequence = sample.sequence;
  } else {
    dds::Stamped<dds::LowState> sample;
    if (!lowstate_->ReadLatest(&sample) || !DecodeWirelessRemote(sample.msg.wireless_remote, &decoded)) {
      return false;
    }
    decoded.receive_ns = sample.receive_ns;
    decoded.sequence = sample.sequence;
  }
  decoded.active = true;
  *out = decoded;
  return true;
}

}  // namespace burrow::drivers::input

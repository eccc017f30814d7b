#include "sim_bridge/remote.h"

#include <algorithm>
#include <cstring>

#include "drivers/input/gamepad.h"

namespace burrow::sim {
namespace {

// Byte offsets inside wireless_remote (notes go2_dds_interface.md §1.6).
constexpr int kButtonsOffset = 2;
constexpr int kLxOffset = 4;
constexpr int kRxOffset = 8;
constexpr int kRyOffset = 12;
constexpr int kL2Offset = 16;
constexpr int kLyOffset = 20;

// The robot is little-endian; write explicitly so the bytes do not depend on the host.
void PutFloat(float value, std::uint8_t* p) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(bits >> (8 * k));
}

}  // namespace

RemoteKeyframe RemoteScript::At(double time) const {
  const auto after = std::upper_bound(keyframes_.begin(), keyframes_.end(), time,
                                      [](double t, const RemoteKeyframe& k) { return t < k.time; });
  return after == keyframes_.begin() ? RemoteKeyframe{} : *(after - 1);
}

void EncodeWirelessRemote(const RemoteKeyframe& remote, std::uint8_t (&bytes)[kWirelessRemoteBytes]) {
  std::memset(bytes, 0, sizeof(bytes));
  bytes[kButtonsOffset] = static_cast<std::uint8_t>(remote.buttons & 0xFF);
  bytes[kButtonsOffset + 1] = static_cast<std::uint8_t>(remote.buttons >> 8);
  PutFloat(remote.lx, bytes + kLxOffset);
  PutFloat(remote.rx, bytes + kRxOffset);
  PutFloat(remote.ry, bytes + kRyOffset);
  // The analog L2 trigger: fully pressed while the L2 button is held.
  PutFloat((remote.buttons & drivers::input::kButtonL2) ? 1.0f : 0.0f, bytes + kL2Offset);
  PutFloat(remote.ly, bytes + kLyOffset);
}

void ToWirelessController(const RemoteKeyframe& remote, drivers::dds::WirelessController* msg) {
  msg->lx = remote.lx;
  msg->ly = remote.ly;
  msg->rx = remote.rx;
  msg->ry = remote.ry;
  msg->keys = remote.buttons;
}

}  // namespace burrow::sim

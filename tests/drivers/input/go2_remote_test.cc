// Decoding of the Go2 remote's two wire forms against hand-built buffers (layout: notes
// go2_dds_interface.md §1.5-1.6).

#include "drivers/input/go2_remote.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace burrow::drivers::input {
namespace {

void PutFloat(std::uint8_t (&bytes)[kWirelessRemoteBytes], int offset, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int i = 0; i < 4; ++i) {
    bytes[offset + i] = static_cast<std::uint8_t>(bits >> (8 * i));  // little-endian
  }
}

struct Remote {
  std::uint8_t bytes[kWirelessRemoteBytes] = {};
  Remote(std::uint16_t buttons, float lx, float rx, float ry, float l2, float ly) {
    bytes[0] = 0x55;  // head, ignored
    bytes[1] = 0x51;
    bytes[2] = static_cast<std::uint8_t>(buttons & 0xff);
    bytes[3] = static_cast<std::uint8_t>(buttons >> 8);
    PutFloat(bytes, 4, lx);
    PutFloat(bytes, 8, rx);
    PutFloat(bytes, 12, ry);
    PutFloat(bytes, 16, l2);
    PutFloat(bytes, 20, ly);
    for (int i = 24; i < kWirelessRemoteBytes; ++i) bytes[i] = 0xA5;  // unused tail
  }
};

TEST(Go2RemoteTest, FloatsAreInTheOrderLxRxRyL2Ly) {
  const Remote r(0, 0.1f, 0.2f, 0.3f, 0.9f, 0.5f);
  GamepadState s;
  ASSERT_TRUE(DecodeWirelessRemote(r.bytes, &s));
  EXPECT_FLOAT_EQ(s.lx, 0.1f);
  EXPECT_FLOAT_EQ(s.rx, 0.2f);
  EXPECT_FLOAT_EQ(s.ry, 0.3f);
  EXPECT_FLOAT_EQ(s.ly, 0.5f);  // byte 20, not byte 8
}

TEST(Go2RemoteTest, ButtonBitsFollowTheRemoteLayout) {
  // Bit i of the little-endian uint16 at bytes 2..3.
  const struct {
    int bit;
    std::uint16_t button;
  } cases[] = {{0, kButtonR1},  {1, kButtonL1},     {2, kButtonStart}, {3, kButtonSelect},
               {4, kButtonR2},  {5, kButtonL2},     {6, kButtonF1},    {7, kButtonF2},
               {8, kButtonA},   {9, kButtonB},      {10, kButtonX},    {11, kButtonY},
               {12, kButtonUp}, {13, kButtonRight}, {14, kButtonDown}, {15, kButtonLeft}};
  for (const auto& c : cases) {
    const Remote r(static_cast<std::uint16_t>(1u << c.bit), 0, 0, 0, 0, 0);
    GamepadState s;
    ASSERT_TRUE(DecodeWirelessRemote(r.bytes, &s));
    EXPECT_EQ(s.buttons, c.button) << "bit " << c.bit;
  }
  // Byte 3 holds the high bits: A is bit 0 of byte 3.
  Remote a(0, 0, 0, 0, 0, 0);
  a.bytes[3] = 0x01;
  GamepadState s;
  ASSERT_TRUE(DecodeWirelessRemote(a.bytes, &s));
  EXPECT_EQ(s.buttons, kButtonA);
}

TEST(Go2RemoteTest, SwitchedOffRemoteDecodesToCentredSticks) {
  const std::uint8_t zeros[kWirelessRemoteBytes] = {};
  GamepadState s;
  s.lx = 0.7f;
  ASSERT_TRUE(DecodeWirelessRemote(zeros, &s));
  EXPECT_EQ(s.lx, 0.0f);
  EXPECT_EQ(s.ly, 0.0f);
  EXPECT_EQ(s.buttons, 0);
}

TEST(Go2RemoteTest, RejectsNonFiniteAndOutOfRangeSticks) {
  GamepadState s;
  s.ly = 0.25f;
  EXPECT_FALSE(
      DecodeWirelessRemote(Remote(0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 0).bytes, &s));
  EXPECT_FALSE(DecodeWirelessRemote(Remote(0, 0, 0, 0, 0, 1.5f).bytes, &s));
  EXPECT_FLOAT_EQ(s.ly, 0.25f);  // untouched on failure
  // The analog L2 float is not a stick and is not range-checked.
  EXPECT_TRUE(DecodeWirelessRemote(Remote(0, 0, 0, 0, 7.0f, 0).bytes, &s));
}

TEST(Go2RemoteTest, WirelessControllerMessageDecodes) {
  dds::WirelessController msg{};
  msg.lx = -0.25f;
  msg.ly = 1.0f;
  msg.rx = 0.5f;
  msg.ry = -1.0f;
  msg.keys = kButtonL2 | kButtonA;
  GamepadState s;
  ASSERT_TRUE(DecodeWirelessController(msg, &s));
  EXPECT_FLOAT_EQ(s.lx, -0.25f);
  EXPECT_FLOAT_EQ(s.ly, 1.0f);
  EXPECT_FLOAT_EQ(s.rx, 0.5f);
  EXPECT_FLOAT_EQ(s.ry, -1.0f);
  EXPECT_EQ(s.buttons, kButtonL2 | kButtonA);
  msg.rx = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(DecodeWirelessController(msg, &s));
}

}  // namespace
}  // namespace burrow::drivers::input

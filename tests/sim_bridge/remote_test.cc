#include "sim_bridge/remote.h"

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "drivers/input/go2_remote.h"

namespace burrow::sim {
namespace {

Scenario WithRemote(const std::string& remote) {
  return Scenario::FromString("robot:\n  description: " BURROW_SOURCE_DIR
                              "/config/robots/go2/robot.yaml\nworld:\n  type: flat\nremote:\n" +
                                  remote,
                              "remote.yaml");
}

TEST(RemoteScript, HoldsEachKeyframeUntilTheNextAndReadsZeroBeforeTheFirst) {
  const Scenario scenario =
      WithRemote("  - {t: 1.0, ly: 0.5, buttons: [start, r1]}\n  - {t: 2.5, rx: -1.0}\n");
  const RemoteScript script(scenario.remote);
  ASSERT_TRUE(script.active());
  EXPECT_EQ(script.At(0.99).ly, 0.0f);
  EXPECT_EQ(script.At(1.0).ly, 0.5f);
  EXPECT_EQ(script.At(2.49).buttons, drivers::input::kButtonStart | drivers::input::kButtonR1);
  EXPECT_EQ(script.At(2.5).ly, 0.0f);
  EXPECT_EQ(script.At(2.5).rx, -1.0f);
  EXPECT_EQ(script.At(1e6).buttons, 0u);
  EXPECT_FALSE(RemoteScript({}).active());
}

TEST(RemoteScript, EncodingDecodesBackThroughTheControllersDecoders) {
  RemoteKeyframe frame;
  frame.lx = -0.25f;
  frame.ly = 0.75f;
  frame.rx = 1.0f;
  frame.ry = -0.5f;
  frame.buttons = drivers::input::kButtonL2 | drivers::input::kButtonLeft;
  std::uint8_t bytes[kWirelessRemoteBytes];
  EncodeWirelessRemote(frame, bytes);
  drivers::input::GamepadState pad;
  ASSERT_TRUE(drivers::input::DecodeWirelessRemote(bytes, &pad));
  EXPECT_EQ(pad.lx, frame.lx);
  EXPECT_EQ(pad.ly, frame.ly);
  EXPECT_EQ(pad.rx, frame.rx);
  EXPECT_EQ(pad.ry, frame.ry);
  EXPECT_EQ(pad.buttons, frame.buttons);
  // Layout facts (notes go2_dds_interface.md §1.6): buttons little-endian at 2..3, L2 float at 16.
  EXPECT_EQ(bytes[2], 0x20);       // L2 is bit 5
  EXPECT_EQ(bytes[3], 0x80);       // left is bit 15
  EXPECT_EQ(bytes[16 + 3], 0x3F);  // 1.0f = 0x3F800000, little-endian
  EXPECT_EQ(bytes[16 + 2], 0x80);

  drivers::dds::WirelessController message{};
  ToWirelessController(frame, &message);
  ASSERT_TRUE(drivers::input::DecodeWirelessController(message, &pad));
  EXPECT_EQ(pad.lx, frame.lx);
  EXPECT_EQ(pad.buttons, frame.buttons);
}

TEST(RemoteScript, ScenarioErrorsNameTheKey) {
  EXPECT_THROW(WithRemote("  - {t: 1.0, buttons: [turbo]}\n"), common::ConfigError);
  try {
    WithRemote("  - {t: 1.0}\n  - {t: 1.0, ly: 1}\n");
    FAIL() << "non-increasing times accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("remote.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".t"), std::string::npos) << e.what();
  }
  try {
    WithRemote("  - {t: 1.0, ly: 1.5}\n");
    FAIL() << "stick beyond 1 accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ly"), std::string::npos) << e.what();
  }
  try {
    WithRemote("  - {t: 1.0, lj: 0.5}\n");
    FAIL() << "unknown key accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lj"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace burrow::sim

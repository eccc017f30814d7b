#include "sim_bridge/remote.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "drivers/input/command_shaper.h"
#include "drivers/input/go2_remote.h"
#include "tests/support/thrown_message.h"

namespace burrow::sim {
namespace {

using ::burrow::test_support::ThrownMessage;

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
  const std::string non_increasing =
      ThrownMessage<common::ConfigError>([] { WithRemote("  - {t: 1.0}\n  - {t: 1.0, ly: 1}\n"); });
  EXPECT_NE(non_increasing.find("remote.yaml"), std::string::npos) << non_increasing;
  EXPECT_NE(non_increasing.find(".t"), std::string::npos) << non_increasing;
  const std::string beyond_one =
      ThrownMessage<common::ConfigError>([] { WithRemote("  - {t: 1.0, ly: 1.5}\n"); });
  EXPECT_NE(beyond_one.find("ly"), std::string::npos) << beyond_one;
  const std::string unknown_key =
      ThrownMessage<common::ConfigError>([] { WithRemote("  - {t: 1.0, lj: 0.5}\n"); });
  EXPECT_NE(unknown_key.find("lj"), std::string::npos) << unknown_key;
}

// The operator as burrow-eval writes it: the controller's stick shaping (asymmetric ranges, a
// deadzone and expo) and steering gains.
Scenario WithOperator() {
  return Scenario::FromString(
      "robot:\n  description: " BURROW_SOURCE_DIR
      "/config/robots/go2/robot.yaml\nworld:\n  type: flat\nremote:\n  - {t: 4.0, buttons: [start]}\n"
      "operator:\n  start_s: 4.0\n  profile: [{t: 0, vx: 0.5}, {t: 2, vx: 0.2, vy: -0.1, wz: 0.3}]\n"
      "  shaping: {vx: [-0.6, 1.5], vy: [-0.5, 0.5], wz: [-1.0, 1.0], deadzone: 0.1, expo: 0.3}\n"
      "  heading_gain: 1.0\n  centering_gain: 2.0\n  max_steer_rate: 0.5\n",
      "operator.yaml");
}

// What the controller makes of the operator's sticks: its own shaper with the same shaping.
common::VelocityCommand Shaped(const RemoteKeyframe& remote) {
  drivers::input::ShaperConfig c;
  c.vx = {-0.6, 1.5};
  c.vy = {-0.5, 0.5};
  c.wz = {-1.0, 1.0};
  c.deadzone = 0.1;
  c.expo = 0.3;
  c.max_accel_vx = c.max_accel_vy = c.max_accel_wz = 0.0;
  drivers::input::CommandShaper shaper(c);
  drivers::input::GamepadState pad;
  pad.lx = remote.lx;
  pad.ly = remote.ly;
  pad.rx = remote.rx;
  pad.active = true;
  pad.sequence = 1;
  common::VelocityCommand out;
  EXPECT_EQ(shaper.Shape(pad, 0, 0.0, &out), drivers::input::CommandStatus::kLive);
  return out;
}

TEST(RemoteScript, OperatorSticksGiveTheProfileThroughTheControllersShaping) {
  const Scenario scenario = WithOperator();
  const RemoteScript script(scenario.remote, scenario.remote_operator);
  // Before start_s: the script alone (no sticks).
  EXPECT_EQ(script.At(3.99, 0.0, 0.0).ly, 0.0f);
  const RemoteKeyframe first = script.At(4.5, 0.0, 0.0);
  EXPECT_EQ(first.buttons, drivers::input::kButtonStart);  // the script's buttons stay
  EXPECT_NEAR(Shaped(first).vx, 0.5, 1e-6);
  EXPECT_NEAR(Shaped(first).wz, 0.0, 1e-9);
  const common::VelocityCommand later = Shaped(script.At(6.0, 0.0, 0.0));
  EXPECT_NEAR(later.vx, 0.2, 1e-6);
  EXPECT_NEAR(later.vy, -0.1, 1e-6);
  EXPECT_NEAR(later.wz, 0.3, 1e-6);
}

TEST(RemoteScript, OperatorSteersOnTheTruthYawAndLateralOffsetWithinItsLimit) {
  const Scenario scenario = WithOperator();
  const RemoteScript script(scenario.remote, scenario.remote_operator);
  EXPECT_NEAR(Shaped(script.At(4.5, 0.2, 0.0)).wz, -0.2, 1e-6);   // turned left: turn right
  EXPECT_NEAR(Shaped(script.At(4.5, 0.0, 0.1)).wz, -0.2, 1e-6);   // left of the line: turn right
  EXPECT_NEAR(Shaped(script.At(4.5, 0.0, -1.0)).wz, 0.5, 1e-6);   // clamped at max_steer_rate
  EXPECT_GT(Shaped(script.At(4.5, 2.0 * M_PI - 0.1, 0.0)).wz, 0.0);  // yaw wraps
}

// In a bend the law steers by the centre line's tangent and lateral offset: following the tangent
// on the line it adds nothing, whatever the world yaw; off either it steers as in a straight pipe.
TEST(RemoteScript, OperatorSteersAlongTheTangentOfABentCentreLine) {
  const Scenario scenario = WithOperator();
  const RemoteScript script(scenario.remote, scenario.remote_operator);
  PipeOptions pipe;
  pipe.bend = {true, 6.0, 90.0, 1.2};
  const PipeCentreline line(pipe);
  for (const double s : {7.0, 7.5, 12.0}) {  // in the bend (tangents 0.83, 1.25 rad) and after it
    const CentrelinePose at = line.PoseAt(s);
    ASSERT_GT(at.heading, 0.5);
    const auto steered = [&](double yaw, double lateral) {
      return Shaped(script.At(4.5, yaw,
                              line.Project(at.x - lateral * std::sin(at.heading),
                                           at.y + lateral * std::cos(at.heading))))
          .wz;
    };
    EXPECT_NEAR(steered(at.heading, 0.0), 0.0, 1e-6) << s;
    EXPECT_NEAR(steered(at.heading + 0.2, 0.0), -0.2, 1e-6) << s;  // turned left of the tangent
    EXPECT_NEAR(steered(at.heading, 0.1), -0.2, 1e-6) << s;        // left of the line
    EXPECT_NEAR(steered(0.0, 0.0), 0.5, 1e-6) << s;                // facing +x: turn left, clamped
  }
}

TEST(RemoteScript, OperatorMistakesAreNamed) {
  const std::string base = "robot:\n  description: " BURROW_SOURCE_DIR
                           "/config/robots/go2/robot.yaml\nworld:\n  type: flat\n";
  const auto error = [&](const std::string& op) {
    return ThrownMessage<common::ConfigError>(
        [&] { Scenario::FromString(base + "operator:\n" + op, "bad.yaml"); });
  };
  const std::string shaping = "  shaping: {vx: [-1, 1], vy: [-1, 1], wz: [-1, 1]}\n";
  EXPECT_NE(error("  start_s: 1\n  profile: [{t: 1, vx: 0.5}]\n" + shaping).find("operator.profile[0].t"),
            std::string::npos);
  EXPECT_NE(error("  start_s: 1\n  profile: [{t: 0, vx: 0.5}]\n  shaping: {vx: [0.2, 1], vy: [-1, 1], wz: "
                  "[-1, 1]}\n")
                .find("operator.shaping.vx"),
            std::string::npos);
  EXPECT_NE(error("  start_s: 1\n  profile: [{t: 0, vx: 0.5}]\n" + shaping + "  steer: 1\n").find("steer"),
            std::string::npos);
}

}  // namespace
}  // namespace burrow::sim

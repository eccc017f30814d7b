#include "drivers/dds/messages.h"

#include <cstddef>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "drivers/dds/crc.h"

namespace burrow::drivers::dds {
namespace {

// A typo in a type or topic name means a real robot never matches; these are the exact strings
// (notes §1.1, §1.2).
TEST(MessagesTest, DdsTypeNamesAreExact) {
  EXPECT_STREQ(MessageTraits<LowState>::descriptor()->m_typename, "unitree_go::msg::dds_::LowState_");
  EXPECT_STREQ(MessageTraits<LowCmd>::descriptor()->m_typename, "unitree_go::msg::dds_::LowCmd_");
  EXPECT_STREQ(MessageTraits<WirelessController>::descriptor()->m_typename,
               "unitree_go::msg::dds_::WirelessController_");
  EXPECT_STREQ(MessageTraits<SportModeState>::descriptor()->m_typename,
               "unitree_go::msg::dds_::SportModeState_");
  EXPECT_STREQ(MessageTraits<Request>::descriptor()->m_typename, "unitree_api::msg::dds_::Request_");
  EXPECT_STREQ(MessageTraits<Response>::descriptor()->m_typename, "unitree_api::msg::dds_::Response_");
  EXPECT_STREQ(unitree_go_msg_dds__MotorState__desc.m_typename, "unitree_go::msg::dds_::MotorState_");
  EXPECT_STREQ(unitree_go_msg_dds__MotorCmd__desc.m_typename, "unitree_go::msg::dds_::MotorCmd_");
  EXPECT_STREQ(unitree_go_msg_dds__IMUState__desc.m_typename, "unitree_go::msg::dds_::IMUState_");
  EXPECT_STREQ(unitree_go_msg_dds__BmsState__desc.m_typename, "unitree_go::msg::dds_::BmsState_");
  EXPECT_STREQ(unitree_go_msg_dds__BmsCmd__desc.m_typename, "unitree_go::msg::dds_::BmsCmd_");
  EXPECT_STREQ(unitree_go_msg_dds__TimeSpec__desc.m_typename, "unitree_go::msg::dds_::TimeSpec_");
  EXPECT_STREQ(unitree_go_msg_dds__PathPoint__desc.m_typename, "unitree_go::msg::dds_::PathPoint_");
}

TEST(MessagesTest, TopicNamesAreExact) {
  EXPECT_STREQ(kTopicLowState, "rt/lowstate");
  EXPECT_STREQ(kTopicLowCmd, "rt/lowcmd");
  EXPECT_STREQ(kTopicWirelessController, "rt/wirelesscontroller");
  EXPECT_STREQ(kTopicSportModeState, "rt/sportmodestate");
  EXPECT_STREQ(kTopicMotionSwitcherRequest, "rt/api/motion_switcher/request");
  EXPECT_STREQ(kTopicMotionSwitcherResponse, "rt/api/motion_switcher/response");
}

TEST(MessagesTest, TypesAreKeyless) {
  EXPECT_EQ(MessageTraits<LowState>::descriptor()->m_nkeys, 0u);
  EXPECT_EQ(MessageTraits<LowCmd>::descriptor()->m_nkeys, 0u);
  EXPECT_EQ(MessageTraits<Request>::descriptor()->m_nkeys, 0u);
}

// The idlc C structs have exactly the robot's C layout (notes §1.3, §1.4).
TEST(MessagesTest, LowCmdLayoutIs812Bytes) {
  EXPECT_EQ(sizeof(LowCmd), 812u);
  EXPECT_EQ(sizeof(MotorCmd), 36u);
  EXPECT_EQ(offsetof(LowCmd, level_flag), 2u);
  EXPECT_EQ(offsetof(LowCmd, sn), 4u);
  EXPECT_EQ(offsetof(LowCmd, version), 12u);
  EXPECT_EQ(offsetof(LowCmd, bandwidth), 20u);
  EXPECT_EQ(offsetof(LowCmd, motor_cmd), 24u);
  EXPECT_EQ(offsetof(MotorCmd, q), 4u);
  EXPECT_EQ(offsetof(MotorCmd, kd), 20u);
  EXPECT_EQ(offsetof(MotorCmd, reserve), 24u);
  EXPECT_EQ(offsetof(LowCmd, bms_cmd), 744u);
  EXPECT_EQ(offsetof(LowCmd, wireless_remote), 748u);
  EXPECT_EQ(offsetof(LowCmd, led), 788u);
  EXPECT_EQ(offsetof(LowCmd, fan), 800u);
  EXPECT_EQ(offsetof(LowCmd, gpio), 802u);
  EXPECT_EQ(offsetof(LowCmd, reserve), 804u);
  EXPECT_EQ(offsetof(LowCmd, crc), 808u);
  EXPECT_EQ(kLowCmdImageSize, sizeof(LowCmd));
}

TEST(MessagesTest, LowStateLayoutIs1180Bytes) {
  EXPECT_EQ(sizeof(LowState), 1180u);
  EXPECT_EQ(sizeof(ImuState), 56u);
  EXPECT_EQ(sizeof(MotorState), 48u);
  EXPECT_EQ(sizeof(unitree_go_msg_dds__BmsState_), 44u);
  EXPECT_EQ(offsetof(LowState, imu_state), 24u);
  EXPECT_EQ(offsetof(LowState, motor_state), 80u);
  EXPECT_EQ(offsetof(MotorState, temperature), 32u);
  EXPECT_EQ(offsetof(MotorState, lost), 36u);
  EXPECT_EQ(offsetof(LowState, bms_state), 1040u);
  EXPECT_EQ(offsetof(LowState, foot_force), 1084u);
  EXPECT_EQ(offsetof(LowState, foot_force_est), 1092u);
  EXPECT_EQ(offsetof(LowState, tick), 1100u);
  EXPECT_EQ(offsetof(LowState, wireless_remote), 1104u);
  EXPECT_EQ(offsetof(LowState, bit_flag), 1144u);
  EXPECT_EQ(offsetof(LowState, adc_reel), 1148u);
  EXPECT_EQ(offsetof(LowState, temperature_ntc1), 1152u);
  EXPECT_EQ(offsetof(LowState, power_v), 1156u);
  EXPECT_EQ(offsetof(LowState, fan_frequency), 1164u);
  EXPECT_EQ(offsetof(LowState, reserve), 1172u);
  EXPECT_EQ(offsetof(LowState, crc), 1176u);
  EXPECT_EQ(kLowStateImageSize, sizeof(LowState));
}

// On a little-endian host the packed image of a struct whose padding is zero is its memory, so
// the field-by-field packer and the idlc layout agree on every offset.
TEST(MessagesTest, PackedImagesEqualZeroPaddedStructMemory) {
  const std::uint16_t one = 1;
  if (reinterpret_cast<const unsigned char*>(&one)[0] != 1) {
    GTEST_SKIP() << "big-endian host: struct memory is not the little-endian image";
  }
  std::mt19937 rng(7);
  const auto random_bytes = [&rng](void* field, std::size_t size) {
    auto* p = static_cast<unsigned char*>(field);
    for (std::size_t i = 0; i < size; ++i) p[i] = static_cast<unsigned char>(rng());
  };
  for (int trial = 0; trial < 20; ++trial) {
    LowCmd cmd;
    std::memset(&cmd, 0, sizeof(cmd));
    random_bytes(cmd.head, sizeof(cmd.head));
    cmd.level_flag = static_cast<std::uint8_t>(rng());
    random_bytes(cmd.sn, sizeof(cmd.sn));
    cmd.bandwidth = static_cast<std::uint16_t>(rng());
    for (MotorCmd& m : cmd.motor_cmd) {
      m.mode = static_cast<std::uint8_t>(rng());
      random_bytes(&m.q, sizeof(float) * 5 + sizeof(m.reserve));
    }
    random_bytes(&cmd.bms_cmd, sizeof(cmd.bms_cmd));
    random_bytes(cmd.wireless_remote, 40 + 12 + 2 + 1);  // wireless_remote, led, fan, gpio are contiguous
    cmd.reserve = rng();
    cmd.crc = rng();
    std::uint8_t cmd_image[kLowCmdImageSize];
    PackLowCmdImage(cmd, cmd_image);
    ASSERT_EQ(std::memcmp(cmd_image, &cmd, sizeof(cmd)), 0);

    LowState state;
    std::memset(&state, 0, sizeof(state));
    random_bytes(&state.head, 4);
    random_bytes(state.sn, 16);
    state.bandwidth = static_cast<std::uint16_t>(rng());
    random_bytes(&state.imu_state, offsetof(ImuState, temperature) + 1);
    for (MotorState& m : state.motor_state) {
      m.mode = static_cast<std::uint8_t>(rng());
      random_bytes(&m.q, sizeof(float) * 7);
      m.temperature = static_cast<std::uint8_t>(rng());
      random_bytes(&m.lost, 12);
    }
    random_bytes(&state.bms_state, sizeof(state.bms_state));
    random_bytes(state.foot_force, 16 + 4 + 40 + 1);  // foot forces, tick, wireless_remote, bit_flag
    state.adc_reel = 0.5f;
    state.temperature_ntc1 = static_cast<std::uint8_t>(rng());
    state.temperature_ntc2 = static_cast<std::uint8_t>(rng());
    random_bytes(&state.power_v, 8 + 8 + 4 + 4);  // power_v, power_a, fan_frequency, reserve, crc
    std::uint8_t state_image[kLowStateImageSize];
    PackLowStateImage(state, state_image);
    ASSERT_EQ(std::memcmp(state_image, &state, sizeof(state)), 0);
  }
}

}  // namespace
}  // namespace burrow::drivers::dds

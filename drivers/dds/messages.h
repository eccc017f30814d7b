#pragma once
// The Go2 DDS message types and the names that must match the robot exactly.
//
// The types are the C structs that Cyclone's idlc generates at build time from drivers/dds/idl/
// (never committed). They are plain fixed-size structs (no pointers) except the RPC envelope, so
// LowState, LowCmd, WirelessController and SportModeState can be copied by value and kept in a
// SeqLock. Sizes and field meanings: ../shared/reference/notes/go2_dds_interface.md §1.

#include <cstddef>
#include <cstdint>

#include "drivers/dds/idl/privileged_state.h"
#include "drivers/dds/idl/unitree_api.h"
#include "drivers/dds/idl/unitree_go.h"

namespace burrow::drivers::dds {

using LowState = unitree_go_msg_dds__LowState_;
using LowCmd = unitree_go_msg_dds__LowCmd_;
using MotorState = unitree_go_msg_dds__MotorState_;
using MotorCmd = unitree_go_msg_dds__MotorCmd_;
using ImuState = unitree_go_msg_dds__IMUState_;
using WirelessController = unitree_go_msg_dds__WirelessController_;
using SportModeState = unitree_go_msg_dds__SportModeState_;
using Request = unitree_api_msg_dds__Request_;
using Response = unitree_api_msg_dds__Response_;
// burrow-sim's privileged observation (idl/privileged_state.idl): simulation only.
using PrivilegedState = burrow_msg_PrivilegedState;
inline constexpr int kMaxScanAxis = 16;     // points per axis of PrivilegedState's grid
inline constexpr int kMaxScanPoints = 256;  // kMaxScanAxis²

// DDS topic names (notes §1.2).
inline constexpr const char* kTopicLowState = "rt/lowstate";
inline constexpr const char* kTopicLowCmd = "rt/lowcmd";
inline constexpr const char* kTopicWirelessController = "rt/wirelesscontroller";
inline constexpr const char* kTopicSportModeState = "rt/sportmodestate";
inline constexpr const char* kTopicMotionSwitcherRequest = "rt/api/motion_switcher/request";
inline constexpr const char* kTopicMotionSwitcherResponse = "rt/api/motion_switcher/response";
inline constexpr const char* kTopicSimPrivileged = "burrow/sim/privileged";  // burrow-sim only

// Motor slots on the wire, of which the Go2 uses the first 12 (SDK order FR, FL, RR, RL; each
// hip, thigh, calf).
inline constexpr int kMotorSlots = 20;
inline constexpr int kUsedMotors = 12;

// LowCmd constants (notes §3).
inline constexpr std::uint8_t kHead0 = 0xFE;
inline constexpr std::uint8_t kHead1 = 0xEF;
inline constexpr std::uint8_t kLevelFlagLowLevel = 0xFF;
inline constexpr std::uint8_t kMotorModeServo = 0x01;
// "Position loop off" / "velocity loop off" sentinels of the motor firmware; only meaningful with
// kp = kd = 0.
inline constexpr float kPosStopF = 2.146e9f;
inline constexpr float kVelStopF = 16000.0f;

// Maps a message type to its idlc descriptor (which carries the DDS type name).
template <typename Msg>
struct MessageTraits;

#define BURROW_DDS_MESSAGE_TRAITS(type, generated)                                  \
  template <>                                                                       \
  struct MessageTraits<type> {                                                      \
    static const dds_topic_descriptor_t* descriptor() { return &generated##_desc; } \
  }
BURROW_DDS_MESSAGE_TRAITS(LowState, unitree_go_msg_dds__LowState_);
BURROW_DDS_MESSAGE_TRAITS(LowCmd, unitree_go_msg_dds__LowCmd_);
BURROW_DDS_MESSAGE_TRAITS(WirelessController, unitree_go_msg_dds__WirelessController_);
BURROW_DDS_MESSAGE_TRAITS(SportModeState, unitree_go_msg_dds__SportModeState_);
BURROW_DDS_MESSAGE_TRAITS(Request, unitree_api_msg_dds__Request_);
BURROW_DDS_MESSAGE_TRAITS(Response, unitree_api_msg_dds__Response_);
BURROW_DDS_MESSAGE_TRAITS(PrivilegedState, burrow_msg_PrivilegedState);
#undef BURROW_DDS_MESSAGE_TRAITS

}  // namespace burrow::drivers::dds

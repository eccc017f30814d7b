// Go2RemoteSource over real Cyclone DDS on loopback (writer and reader in this process, on a
// domain derived from the pid so parallel runs do not collide).

#include <chrono>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "drivers/dds/crc.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/input/go2_remote.h"
#include "tests/drivers/dds/peer_process.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::input {
namespace {

using Clock = std::chrono::steady_clock;

template <typename Writer>
void WaitForReader(const Writer& writer) {
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (writer.matched_readers() == 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_GT(writer.matched_readers(), 0u) << "no reader matched on loopback";
}

// Reads until the source reports a sequence beyond `after`.
GamepadState ReadNewerThan(const Go2RemoteSource& source, std::uint64_t after) {
  GamepadState s;
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < deadline) {
    if (source.Read(&s) && s.sequence > after) return s;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ADD_FAILURE() << "no sample delivered";
  return s;
}

TEST(Go2RemoteSourceTest, DeliversWirelessControllerSamples) {
  dds::Participant participant(dds::ParticipantConfig{dds::testing::UniqueDomain(41), "lo"});
  Go2RemoteSource source(participant);
  dds::Writer<dds::WirelessController> writer(participant, dds::kTopicWirelessController,
                                              dds::kCommandWriterQos);
  WaitForReader(writer);

  GamepadState s;
  EXPECT_FALSE(source.Read(&s));  // nothing yet

  dds::WirelessController msg{};
  msg.lx = 0.25f;
  msg.ly = 0.75f;
  msg.rx = -0.5f;
  msg.ry = 0.125f;
  msg.keys = kButtonL2 | kButtonB;
  const std::int64_t sent_ns = common::MonotonicNs();
  ASSERT_TRUE(writer.Write(msg));
  s = ReadNewerThan(source, 0);
  EXPECT_TRUE(s.active);
  EXPECT_EQ(s.sequence, 1u);
  EXPECT_FLOAT_EQ(s.lx, 0.25f);
  EXPECT_FLOAT_EQ(s.ly, 0.75f);
  EXPECT_FLOAT_EQ(s.rx, -0.5f);
  EXPECT_FLOAT_EQ(s.ry, 0.125f);
  EXPECT_EQ(s.buttons, kButtonL2 | kButtonB);
  EXPECT_GE(s.receive_ns, sent_ns);  // stamped on the same monotonic clock, at receipt

  // An out-of-range sample is dropped by the reader; the previous one stays current.
  msg.ly = 3.0f;
  ASSERT_TRUE(writer.Write(msg));
  msg.ly = -1.0f;
  msg.keys = 0;
  ASSERT_TRUE(writer.Write(msg));
  s = ReadNewerThan(source, 1);
  EXPECT_FLOAT_EQ(s.ly, -1.0f);
  EXPECT_EQ(s.sequence, 2u);

  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) source.Read(&s);
  EXPECT_EQ(counter.count(), 0);
}

TEST(Go2RemoteSourceTest, DecodesTheRemoteInsideLowState) {
  dds::Participant participant(dds::ParticipantConfig{dds::testing::UniqueDomain(42), "lo"});
  dds::LatestReader<dds::LowState> lowstate(participant, dds::kTopicLowState);
  Go2RemoteSource source(lowstate);
  dds::Writer<dds::LowState> writer(participant, dds::kTopicLowState, dds::kCommandWriterQos);
  WaitForReader(writer);

  dds::LowState state{};
  state.imu_state.quaternion[0] = 1.0f;
  state.tick = 7;
  const float ly = 0.5f;
  const float lx = -0.75f;
  state.wireless_remote[2] = 0x20;                          // L2 (bit 5)
  state.wireless_remote[3] = 0x01;                          // A (bit 8)
  std::memcpy(&state.wireless_remote[4], &lx, sizeof(lx));  // little-endian host, as the robot
  std::memcpy(&state.wireless_remote[20], &ly, sizeof(ly));
  state.crc = dds::LowStateCrc(state);
  ASSERT_TRUE(writer.Write(state));

  const GamepadState s = ReadNewerThan(source, 0);
  EXPECT_TRUE(s.active);
  EXPECT_FLOAT_EQ(s.lx, -0.75f);
  EXPECT_FLOAT_EQ(s.ly, 0.5f);
  EXPECT_EQ(s.buttons, kButtonL2 | kButtonA);
}

}  // namespace
}  // namespace burrow::drivers::input

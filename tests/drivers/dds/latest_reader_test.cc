// LatestReader against a real Cyclone writer in the same process (local delivery, one domain).

#include "drivers/dds/latest_reader.h"

#include <chrono>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "drivers/dds/crc.h"
#include "tests/drivers/dds/peer_process.h"

namespace burrow::drivers::dds {
namespace {

using Clock = std::chrono::steady_clock;

LowState StateWithTick(std::uint32_t tick) {
  LowState s{};
  s.imu_state.quaternion[0] = 1.0f;
  s.tick = tick;
  s.motor_state[0].q = 0.1f * static_cast<float>(tick % 10);
  s.crc = LowStateCrc(s);
  return s;
}

class LatestReaderTest : public ::testing::Test {
 protected:
  LatestReaderTest()
      : participant_(ParticipantConfig{testing::UniqueDomain(11), "lo"}),
        reader_(participant_, kTopicLowState),
        writer_(participant_, kTopicLowState, kCommandWriterQos) {
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (writer_.matched_readers() == 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  // Publishes and waits until the reader has taken it.
  void Send(const LowState& s) {
    const std::uint64_t before = reader_.counters().received;
    ASSERT_TRUE(writer_.Write(s));
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (reader_.counters().received == before && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ASSERT_GT(reader_.counters().received, before) << "sample not delivered";
  }

  Participant participant_;
  LatestReader<LowState> reader_;
  Writer<LowState> writer_;
};

TEST_F(LatestReaderTest, NothingReadableBeforeFirstSample) {
  Stamped<LowState> s;
  EXPECT_FALSE(reader_.ReadLatest(&s));
  EXPECT_EQ(reader_.counters().accepted, 0u);
  EXPECT_EQ(reader_.matched_writers(), 1u);
}

TEST_F(LatestReaderTest, NewestSampleWinsWithMonotonicStamp) {
  const auto before =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  Send(StateWithTick(10));
  Send(StateWithTick(11));
  Stamped<LowState> s;
  ASSERT_TRUE(reader_.ReadLatest(&s));
  EXPECT_EQ(s.msg.tick, 11u);
  EXPECT_EQ(s.sequence, 2u);
  EXPECT_GE(s.receive_ns, before);
}

TEST_F(LatestReaderTest, OlderOrRepeatedTickIsOutOfOrderAndDropped) {
  Send(StateWithTick(100));
  Send(StateWithTick(99));
  Send(StateWithTick(100));
  Send(StateWithTick(101));
  const ReaderCounters c = reader_.counters();
  EXPECT_EQ(c.out_of_order, 2u);
  EXPECT_EQ(c.accepted, 2u);
  Stamped<LowState> s;
  ASSERT_TRUE(reader_.ReadLatest(&s));
  EXPECT_EQ(s.msg.tick, 101u);
}

TEST_F(LatestReaderTest, LargeBackwardJumpIsAPublisherRestart) {
  Send(StateWithTick(50000));
  Send(StateWithTick(3));
  EXPECT_EQ(reader_.counters().out_of_order, 0u);
  Stamped<LowState> s;
  ASSERT_TRUE(reader_.ReadLatest(&s));
  EXPECT_EQ(s.msg.tick, 3u);
}

TEST_F(LatestReaderTest, InvalidSamplesAreCountedAndPreviousStaysCurrent) {
  Send(StateWithTick(1));
  LowState nan_state = StateWithTick(2);
  nan_state.motor_state[3].q = std::numeric_limits<float>::quiet_NaN();
  nan_state.crc = LowStateCrc(nan_state);
  Send(nan_state);
  LowState far_state = StateWithTick(3);
  far_state.motor_state[3].q = 1000.0f;
  far_state.crc = LowStateCrc(far_state);
  Send(far_state);
  LowState bad_crc = StateWithTick(4);
  bad_crc.crc ^= 1u;
  Send(bad_crc);
  const ReaderCounters c = reader_.counters();
  EXPECT_EQ(c.received, 4u);
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.invalid, 2u);
  EXPECT_EQ(c.crc_failures, 1u);
  Stamped<LowState> s;
  ASSERT_TRUE(reader_.ReadLatest(&s));
  EXPECT_EQ(s.msg.tick, 1u);
}

// The joystick and sport-state readers use the same machinery with their own checks.
TEST(LatestReaderTopicsTest, WirelessControllerAndSportModeStateAreCheckedAndKept) {
  Participant participant(ParticipantConfig{testing::UniqueDomain(12), "lo"});
  LatestReader<WirelessController> remote_reader(participant, kTopicWirelessController);
  LatestReader<SportModeState> sport_reader(participant, kTopicSportModeState);
  Writer<WirelessController> remote_writer(participant, kTopicWirelessController, kCommandWriterQos);
  Writer<SportModeState> sport_writer(participant, kTopicSportModeState, kCommandWriterQos);
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while ((remote_writer.matched_readers() == 0 || sport_writer.matched_readers() == 0) &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(remote_writer.Write(WirelessController{0.25f, 0.5f, 0.0f, 0.0f, 0x0100}));
  ASSERT_TRUE(remote_writer.Write(WirelessController{3.0f, 0.0f, 0.0f, 0.0f, 0}));  // impossible stick
  SportModeState sport{};
  sport.velocity[0] = 0.3f;
  ASSERT_TRUE(sport_writer.Write(sport));
  while ((remote_reader.counters().received < 2 || sport_reader.counters().received < 1) &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  Stamped<WirelessController> remote;
  ASSERT_TRUE(remote_reader.ReadLatest(&remote));
  EXPECT_EQ(remote.msg.keys, 0x0100);
  EXPECT_EQ(remote.msg.ly, 0.5f);
  EXPECT_EQ(remote_reader.counters().invalid, 1u);
  Stamped<SportModeState> got;
  ASSERT_TRUE(sport_reader.ReadLatest(&got));
  EXPECT_EQ(got.msg.velocity[0], 0.3f);
}

}  // namespace
}  // namespace burrow::drivers::dds

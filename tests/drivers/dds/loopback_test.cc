// Two processes over real Cyclone DDS on `lo`: the peer publishes or receives, this test is the
// other side, exactly as the controller and the robot (or burrow-sim) would be.

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/dds/crc.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/participant.h"
#include "tests/drivers/dds/peer_process.h"

namespace burrow::drivers::dds {
namespace {

using testing::PeerPath;
using testing::PeerProcess;
using testing::UniqueDomain;
using Clock = std::chrono::steady_clock;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

struct Observed {
  std::uint64_t reads_with_new_data = 0;
  int tick_went_backwards = 0;
  int receive_time_went_backwards = 0;
  int receive_time_outside_run = 0;
  int bad_crc_handed_out = 0;
};

// Polls the reader like the control loop does, until the peer exits.
Observed PollUntilExit(const LatestReader<LowState>& reader, PeerProcess* peer, int* exit_code,
                       std::int64_t start_ns) {
  Observed seen;
  std::uint32_t last_tick = 0;
  std::int64_t last_receive = 0;
  std::uint64_t last_sequence = 0;
  std::string output;
  std::thread waiter([&] { *exit_code = peer->Wait(&output); });
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < give_up) {
    Stamped<LowState> s;
    if (reader.ReadLatest(&s) && s.sequence != last_sequence) {
      ++seen.reads_with_new_data;
      if (s.msg.tick <= last_tick) ++seen.tick_went_backwards;
      if (s.receive_ns < last_receive) ++seen.receive_time_went_backwards;
      if (s.receive_ns < start_ns || s.receive_ns > NowNs()) ++seen.receive_time_outside_run;
      if (s.msg.crc != LowStateCrc(s.msg)) ++seen.bad_crc_handed_out;
      last_tick = s.msg.tick;
      last_receive = s.receive_ns;
      last_sequence = s.sequence;
    }
    if (*exit_code != -2) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  waiter.join();
  return seen;
}

void ExpectLowStateStream(const std::vector<std::string>& env, std::uint32_t salt) {
  const std::uint32_t domain = UniqueDomain(salt);
  Participant participant(ParticipantConfig{domain, "lo"});
  LatestReader<LowState> reader(participant, kTopicLowState);
  constexpr std::uint32_t kSamples = 1000;  // 2 s at 500 Hz
  const std::int64_t start = NowNs();
  PeerProcess peer(PeerPath(),
                   {"publish-lowstate", std::to_string(domain), std::to_string(kSamples), "500", "0"}, env);
  int exit_code = -2;
  const Observed seen = PollUntilExit(reader, &peer, &exit_code, start);
  ASSERT_EQ(exit_code, 0) << "peer failed (3: nobody matched within 10 s, i.e. no discovery on lo)";

  const ReaderCounters c = reader.counters();
  // Best effort on loopback: allow a 2 % loss under a loaded CI machine, no more.
  EXPECT_GE(c.received, kSamples * 98 / 100);
  EXPECT_LE(c.received, kSamples);
  EXPECT_EQ(c.accepted, c.received);
  EXPECT_EQ(c.crc_failures, 0u);
  EXPECT_EQ(c.invalid, 0u);
  EXPECT_EQ(c.out_of_order, 0u);
  EXPECT_GT(seen.reads_with_new_data, 0u);
  EXPECT_EQ(seen.tick_went_backwards, 0);
  EXPECT_EQ(seen.receive_time_went_backwards, 0);
  EXPECT_EQ(seen.receive_time_outside_run, 0);
  Stamped<LowState> last;
  ASSERT_TRUE(reader.ReadLatest(&last));
  EXPECT_EQ(last.sequence, c.accepted);
  EXPECT_GE(last.msg.tick, kSamples * 98 / 100);
}

TEST(LoopbackTest, LowStateAt500HzArrivesInOrderWithValidCrc) { ExpectLowStateStream({}, 1); }

// The peer configures Cyclone the way unitree_ros2's setup_local.sh and unitree_sdk2_python do for
// `lo` (CYCLONEDDS_URI, interface lo, default multicast) — burrow's generated config must discover it.
TEST(LoopbackTest, DiscoversAPeerConfiguredLikeUnitreeSdkOnLo) {
  ExpectLowStateStream(
      {"BURROW_PEER_ENV_CONFIG=1",
       "CYCLONEDDS_URI=<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\" "
       "priority=\"default\" multicast=\"default\" /></Interfaces></General></Domain></CycloneDDS>"},
      2);
}

TEST(LoopbackTest, CorruptedLowStateCrcIsCountedAndNeverHandedOut) {
  const std::uint32_t domain = UniqueDomain(3);
  Participant participant(ParticipantConfig{domain, "lo"});
  LatestReader<LowState> reader(participant, kTopicLowState);
  constexpr std::uint32_t kSamples = 500;
  PeerProcess peer(PeerPath(),
                   {"publish-lowstate", std::to_string(domain), std::to_string(kSamples), "500", "5"});
  int exit_code = -2;
  const Observed seen = PollUntilExit(reader, &peer, &exit_code, NowNs());
  ASSERT_EQ(exit_code, 0);
  const ReaderCounters c = reader.counters();
  EXPECT_EQ(seen.bad_crc_handed_out, 0);
  EXPECT_EQ(c.crc_failures + c.accepted, c.received);
  // Every 5th sample is corrupted; allow for best-effort loss as above.
  EXPECT_GE(c.crc_failures, kSamples / 5 * 98 / 100);
  EXPECT_LE(c.crc_failures, kSamples / 5);
}

TEST(LoopbackTest, LowCmdReachesPeerWithCrcVerifiedAndCorruptionDetected) {
  const std::uint32_t domain = UniqueDomain(4);
  Participant participant(ParticipantConfig{domain, "lo"});
  LowCmdWriter writer(participant);
  PeerProcess peer(PeerPath(), {"receive-lowcmd", std::to_string(domain), "4"});
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  while (writer.matched_readers() == 0 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GT(writer.matched_readers(), 0u) << "peer's rt/lowcmd reader not discovered";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  LowCmdBuilder builder;
  constexpr int kCommands = 300;
  constexpr int kCorruptEvery = 10;
  auto next = Clock::now();
  for (int i = 1; i <= kCommands; ++i) {
    ASSERT_EQ(builder.SetTarget(0, MotorTarget{0.001f * i, 0.0f, 20.0f, 0.5f, 0.0f}), TargetStatus::kOk);
    LowCmd cmd = builder.Build();
    if (i % kCorruptEvery == 0 && i != kCommands) cmd.crc ^= 0x10000u;
    ASSERT_TRUE(writer.Write(cmd));
    next += std::chrono::milliseconds(2);
    std::this_thread::sleep_until(next);
  }
  std::string output;
  ASSERT_EQ(peer.Wait(&output), 0) << output;
  unsigned long long received = 0, accepted = 0, crc_failures = 0, invalid = 0;
  float last_q0 = 0.0f;
  ASSERT_EQ(
      std::sscanf(output.c_str(), "received=%llu accepted=%llu crc_failures=%llu invalid=%llu last_q0=%f",
                  &received, &accepted, &crc_failures, &invalid, &last_q0),
      5)
      << output;
  // The peer's reader keeps only the newest sample (KEEP_LAST 1, like the robot's), so under CPU
  // load a sample can be overwritten before the listener takes it; every one that is taken is
  // accounted for, and the newest one always arrives.
  EXPECT_GE(received, static_cast<unsigned long long>(kCommands * 9 / 10)) << output;
  EXPECT_LE(received, static_cast<unsigned long long>(kCommands)) << output;
  EXPECT_GE(crc_failures, 1u) << output;
  EXPECT_LE(crc_failures, static_cast<unsigned long long>(kCommands / kCorruptEvery - 1)) << output;
  EXPECT_EQ(accepted + crc_failures, received) << output;
  EXPECT_EQ(invalid, 0u) << output;
  EXPECT_FLOAT_EQ(last_q0, 0.001f * kCommands);
  EXPECT_EQ(writer.other_writers(), 0u) << "a reader-only peer is not a second writer";
}

TEST(LoopbackTest, SecondLowCmdWriterIsReported) {
  const std::uint32_t domain = UniqueDomain(5);
  Participant participant(ParticipantConfig{domain, "lo"});
  LowCmdWriter writer(participant);
  EXPECT_EQ(writer.other_writers(), 0u) << "our own writer must not count";
  PeerProcess peer(PeerPath(), {"publish-lowcmd", std::to_string(domain), "2"});
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (writer.other_writers() == 0 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(writer.other_writers(), 1u);
  std::string output;
  EXPECT_EQ(peer.Wait(&output), 0);
}

}  // namespace
}  // namespace burrow::drivers::dds

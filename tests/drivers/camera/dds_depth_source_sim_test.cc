// DdsDepthSource against the real burrow-sim process over Cyclone DDS on loopback: the simulated
// D435's frames arrive with the camera's size and intrinsics, increasing sequence numbers,
// simulated-time stamps and plausible depth; burrow-sim's own lockstep repeats (it re-sends the
// current frame while it waits for a LowCmd) are a frozen stream the source counts and never
// delivers; a malformed sample from a second writer is skipped and counted.
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/camera/dds_depth_source.h"
#include "drivers/dds/participant.h"
#include "sim_bridge/sim_robot.h"
#include "tests/drivers/dds/peer_process.h"
#include "tests/sim_bridge/shipped_scenarios.h"

namespace burrow::drivers::camera {
namespace {

namespace dds = drivers::dds;
using dds::testing::PeerProcess;
using dds::testing::UniqueDomain;

const std::string kSimPath = BURROW_BINARY_DIR "/bin/burrow-sim";
constexpr std::int64_t kWaitNs = 100000000;  // 100 ms per WaitFrame
constexpr int kStartupPolls = 300;           // 30 s for start-up, model compile and discovery

// The simulated camera of the shipped pipe scenario, and its frame at t = 0 rendered in-process.
struct LocalCamera {
  LocalCamera()
      : robot(sim::testing::PipeScenario()),
        first_frame(robot.RenderDepth().depth_mm()),
        intrinsics(robot.camera()->intrinsics()) {}
  sim::SimRobot robot;
  std::vector<std::uint16_t> first_frame;
  CameraIntrinsics intrinsics;
};

DdsDepthOptions Options(std::uint32_t domain, const CameraIntrinsics& k) {
  DdsDepthOptions options;
  options.participant = dds::ParticipantConfig{domain, "lo"};
  options.width = k.width;
  options.height = k.height;
  return options;
}

// The first frame, however long burrow-sim takes to start.
bool FirstFrame(DdsDepthSource* source, DepthFrame* frame) {
  for (int i = 0; i < kStartupPolls; ++i)
    if (source->WaitFrame(kWaitNs, frame) == FrameStatus::kFrame) return true;
  return false;
}

TEST(DdsDepthSourceWithBurrowSim, RealtimeFramesHaveTheCameraModelIncreasingSequenceAndPlausibleDepth) {
  const LocalCamera camera;
  const sim::CameraOptions& optics = camera.robot.camera()->options();
  const std::uint32_t domain = UniqueDomain(21);
  DdsDepthSource source(Options(domain, camera.intrinsics));
  PeerProcess sim(kSimPath, {"--scenario", sim::testing::ShippedScenarioPath("pipe.yaml"), "--mode",
                             "realtime", "--domain", std::to_string(domain), "--duration", "2"});
  DepthFrame frame;
  ReserveFrame(camera.intrinsics, &frame);
  ASSERT_TRUE(FirstFrame(&source, &frame)) << source.Describe();
  std::vector<DepthFrame> frames{frame};
  FrameStatus status;
  // Until burrow-sim exits and its writer goes away.
  while ((status = source.WaitFrame(3000000000LL, &frame)) == FrameStatus::kFrame) frames.push_back(frame);
  EXPECT_EQ(status, FrameStatus::kDisconnected);
  std::string output;
  ASSERT_EQ(sim.Wait(&output), 0) << output;

  // 10 Hz for 2 s of simulated time: t = 0 .. 2 s, seq 1..21 (loopback may lose one). On a loaded
  // machine the render thread may skip instants (a real-time simulator drops frames rather than fall
  // behind; measured: 14 frames with four busy processes on two cores), so the count has slack.
  EXPECT_GE(frames.size(), 10u);
  const std::int64_t period_ns = std::llround(1e9 / optics.rate_hz);
  const std::uint16_t near_counts = static_cast<std::uint16_t>(std::lround(optics.min_range * 1000.0));
  const std::uint16_t far_counts = static_cast<std::uint16_t>(std::lround(optics.max_range * 1000.0));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const DepthFrame& f = frames[i];
    EXPECT_EQ(f.intrinsics, camera.intrinsics) << i;
    EXPECT_EQ(f.depth_unit_m, 0.001);
    // Capture time is burrow-sim's simulated time of the frame: an instant of the camera's rate,
    // never before its sequence number's.
    EXPECT_EQ(f.capture_time_ns % period_ns, 0) << i;
    EXPECT_GE(f.capture_time_ns, static_cast<std::int64_t>(f.sequence - 1) * period_ns) << i;
    if (i > 0) {
      EXPECT_GT(f.sequence, frames[i - 1].sequence);
      EXPECT_GT(f.capture_time_ns, frames[i - 1].capture_time_ns);
      EXPECT_GE(f.receive_time_ns, frames[i - 1].receive_time_ns);
    }
    ASSERT_EQ(f.data.size(), static_cast<std::size_t>(camera.intrinsics.width) * camera.intrinsics.height);
    std::size_t valid = 0;
    for (const std::uint16_t z : f.data) {
      if (z == 0) continue;
      ++valid;
      EXPECT_GE(z, near_counts);
      EXPECT_LE(z, far_counts);
    }
    // Inside the pipe the camera sees the pipe and its floor almost everywhere.
    EXPECT_GT(valid, f.data.size() / 2) << "frame " << f.sequence;
  }
  EXPECT_LE(frames.back().capture_time_ns, 20 * period_ns);  // t = 2 s is the last instant
  EXPECT_GE(frames.back().capture_time_ns, 15 * period_ns);
  const SourceStats stats = source.stats();
  EXPECT_EQ(stats.frames, frames.size());
  EXPECT_EQ(stats.invalid, 0u);
  EXPECT_EQ(stats.repeated, 0u);  // real time never repeats a frame
  // A gap is only seen once a later frame arrives, so a lost last frame is not "missed".
  EXPECT_EQ(stats.missed, frames.back().sequence - frames.front().sequence + 1u - frames.size());
  EXPECT_EQ(stats.disconnects, 1u);
}

TEST(DdsDepthSourceWithBurrowSim, LockstepRepeatsAreAFrozenStreamAndAMalformedSampleIsSkipped) {
  const LocalCamera camera;
  const std::uint32_t domain = UniqueDomain(22);
  DdsDepthSource source(Options(domain, camera.intrinsics));
  // Nobody answers the LowState of t = 0, so burrow-sim re-sends it and its depth frame (seq 1)
  // every 50 ms and never advances.
  PeerProcess sim(kSimPath, {"--scenario", sim::testing::ShippedScenarioPath("pipe.yaml"), "--mode",
                             "lockstep", "--domain", std::to_string(domain)});
  DepthFrame frame;
  ReserveFrame(camera.intrinsics, &frame);
  ASSERT_TRUE(FirstFrame(&source, &frame)) << source.Describe();
  EXPECT_EQ(frame.sequence, 1u);
  EXPECT_EQ(frame.capture_time_ns, 0);
  EXPECT_EQ(frame.data, camera.first_frame);  // bit-identical to the in-process render of t = 0

  // A second writer on the topic sends a sample whose data is one pixel short.
  dds::Participant participant(dds::ParticipantConfig{domain, "lo"});
  dds::Writer<DepthImageMsg> writer(participant, kTopicSimDepth, {true, 1});
  std::vector<std::uint16_t> pixels(frame.data.size() - 1, 1000);
  DepthImageMsg bad{};
  bad.seq = 2;
  bad.width = static_cast<std::uint32_t>(camera.intrinsics.width);
  bad.height = static_cast<std::uint32_t>(camera.intrinsics.height);
  bad.fx = bad.fy = 200.0;
  bad.cx = bad.cy = 100.0;
  bad.depth_unit = 0.001;
  std::strncpy(bad.encoding, kDepthEncodingZ16, sizeof(bad.encoding) - 1);
  bad.data._buffer = pixels.data();
  bad.data._length = bad.data._maximum = static_cast<std::uint32_t>(pixels.size());
  bad.data._release = false;
  for (int i = 0; i < kStartupPolls && writer.matched_readers() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(writer.matched_readers(), 0u);
  ASSERT_TRUE(writer.Write(bad));

  bool delivered = false;
  for (int i = 0; i < 50 && (source.stats().invalid == 0 || source.stats().repeated < 3); ++i)
    delivered = delivered || source.WaitFrame(kWaitNs, &frame) == FrameStatus::kFrame;
  EXPECT_FALSE(delivered) << "a repeat or the malformed sample was handed over as a new frame";
  const SourceStats stats = source.stats();
  EXPECT_EQ(stats.frames, 1u);
  EXPECT_GE(stats.repeated, 3u);
  EXPECT_EQ(stats.invalid, 1u);
  EXPECT_STREQ(source.last_rejection(), "data length is not width * height");
  EXPECT_EQ(frame.data, camera.first_frame);  // untouched by what was skipped
}

}  // namespace
}  // namespace burrow::drivers::camera

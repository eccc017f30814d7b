// DdsDepthSource over real Cyclone DDS on loopback, fed by a DepthImage writer in this process:
// field-for-field delivery, repeats and malformed samples skipped and counted, writers lost and
// regained. (Against the real burrow-sim: dds_depth_source_sim_test.cc.)
#include "drivers/camera/dds_depth_source.h"

#include <chrono>
#include <cstring>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/monotonic_clock.h"
#include "tests/drivers/dds/peer_process.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::camera {
namespace {

namespace dds = drivers::dds;
using dds::testing::UniqueDomain;

constexpr std::int64_t kPollNs = 50000000;  // 50 ms per WaitFrame while waiting for a condition
constexpr auto kDiscoveryTimeout = std::chrono::seconds(10);

// Calls `step` until it returns true or the timeout passes; false on timeout.
bool Eventually(const std::function<bool()>& step) {
  const auto give_up = std::chrono::steady_clock::now() + kDiscoveryTimeout;
  while (std::chrono::steady_clock::now() < give_up) {
    if (step()) return true;
  }
  return false;
}

// Publishes hand-made DepthImages on the source's topic.
class TestWriter {
 public:
  explicit TestWriter(std::uint32_t domain)
      : participant_(dds::ParticipantConfig{domain, "lo"}),
        writer_(participant_, kTopicSimDepth, {true, 1}) {}

  // A valid width x height image with every pixel `value`.
  DepthImageMsg Image(std::uint32_t seq, std::uint16_t value, std::uint32_t width = 4,
                      std::uint32_t height = 3) {
    pixels_.assign(static_cast<std::size_t>(width) * height, value);
    for (std::size_t i = 0; i < pixels_.size(); ++i) pixels_[i] = static_cast<std::uint16_t>(value + i);
    DepthImageMsg msg{};
    msg.stamp_ns = 1000000ull * seq;
    msg.seq = seq;
    msg.width = width;
    msg.height = height;
    msg.fx = 3.5;
    msg.fy = 3.25;
    msg.cx = 2.0;
    msg.cy = 1.5;
    msg.depth_unit = 0.001;
    msg.min_range = 0.11;
    msg.max_range = 10.0;
    std::strncpy(msg.encoding, kDepthEncodingZ16, sizeof(msg.encoding) - 1);
    msg.data._buffer = pixels_.data();
    msg.data._length = msg.data._maximum = static_cast<std::uint32_t>(pixels_.size());
    msg.data._release = false;
    return msg;
  }
  void Write(const DepthImageMsg& msg) { ASSERT_TRUE(writer_.Write(msg)); }
  bool matched() const { return writer_.matched_readers() > 0; }

 private:
  dds::Participant participant_;
  dds::Writer<DepthImageMsg> writer_;
  std::vector<std::uint16_t> pixels_;
};

DdsDepthOptions Options(std::uint32_t domain) {
  DdsDepthOptions options;
  options.participant = dds::ParticipantConfig{domain, "lo"};
  return options;
}

// Source and writer matched both ways, so nothing written from now on is lost to discovery.
void AwaitMatch(const DdsDepthSource& source, const TestWriter& writer) {
  ASSERT_TRUE(Eventually([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return source.matched_writers() > 0 && writer.matched();
  }));
}

// Waits for the next frame (up to the discovery timeout).
FrameStatus NextFrame(DdsDepthSource* source, DepthFrame* frame) {
  FrameStatus status = FrameStatus::kTimeout;
  Eventually([&] { return (status = source->WaitFrame(kPollNs, frame)) == FrameStatus::kFrame; });
  return status;
}

TEST(DdsDepthSource, DeliversAFrameFieldForField) {
  const std::uint32_t domain = UniqueDomain(1);
  DdsDepthSource source(Options(domain));
  TestWriter writer(domain);
  AwaitMatch(source, writer);
  const DepthImageMsg sent = writer.Image(1, 1500);
  DepthFrame frame;
  ReserveFrame(CameraIntrinsics{4, 3, 1, 1, 0, 0}, &frame);
  const std::uint16_t* buffer = frame.data.data();
  const std::int64_t before = common::MonotonicNs();
  writer.Write(sent);
  ASSERT_EQ(NextFrame(&source, &frame), FrameStatus::kFrame);
  EXPECT_EQ(frame.sequence, 1u);
  EXPECT_EQ(frame.capture_time_ns, 1000000);  // the sender's stamp_ns
  EXPECT_GE(frame.receive_time_ns, before);
  EXPECT_LE(frame.receive_time_ns, common::MonotonicNs());
  EXPECT_EQ(frame.intrinsics, (CameraIntrinsics{4, 3, 3.5, 3.25, 2.0, 1.5}));
  EXPECT_EQ(source.intrinsics(), frame.intrinsics);
  EXPECT_EQ(frame.depth_unit_m, 0.001);
  EXPECT_EQ(frame.data, std::vector<std::uint16_t>(sent.data._buffer, sent.data._buffer + 12));
  EXPECT_EQ(frame.data.data(), buffer);  // copied into the reserved buffer
  EXPECT_EQ(source.stats().frames, 1u);
  EXPECT_NE(source.Describe().find("burrow/sim/depth"), std::string::npos) << source.Describe();
}

TEST(DdsDepthSource, SteadyStateFramesAreTakenWithoutAllocating) {
  ASSERT_TRUE(tools::AllocationCounter::Works());
  const std::uint32_t domain = UniqueDomain(7);
  DdsDepthOptions options = Options(domain);
  options.width = 4;
  options.height = 3;
  DdsDepthSource source(options);
  TestWriter writer(domain);
  AwaitMatch(source, writer);
  DepthFrame frame;
  ReserveFrame(CameraIntrinsics{4, 3, 1, 1, 0, 0}, &frame);
  long allocations = 0;
  for (std::uint32_t seq = 1; seq <= 5; ++seq) {
    writer.Write(writer.Image(seq, static_cast<std::uint16_t>(100 * seq)));
    FrameStatus status = FrameStatus::kTimeout;
    for (int i = 0; i < 100 && status != FrameStatus::kFrame; ++i) {
      tools::AllocationCounter counter;  // this thread only: the writer's side is not counted
      status = source.WaitFrame(kPollNs, &frame);
      allocations += counter.count();
    }
    ASSERT_EQ(status, FrameStatus::kFrame);
    EXPECT_EQ(frame.data[0], 100 * seq);
  }
  EXPECT_EQ(allocations, 0);
}

TEST(DdsDepthSource, RepeatedSequenceIsDroppedAndCounted) {
  const std::uint32_t domain = UniqueDomain(2);
  DdsDepthSource source(Options(domain));
  TestWriter writer(domain);
  AwaitMatch(source, writer);
  DepthFrame frame;
  writer.Write(writer.Image(1, 100));
  ASSERT_EQ(NextFrame(&source, &frame), FrameStatus::kFrame);
  writer.Write(writer.Image(1, 200));  // same seq, other pixels: a sender repeating itself
  bool delivered = false;
  EXPECT_TRUE(Eventually([&] {
    delivered = delivered || source.WaitFrame(kPollNs, &frame) == FrameStatus::kFrame;
    return source.stats().repeated == 1;
  }));
  EXPECT_FALSE(delivered);
  EXPECT_EQ(frame.data[0], 100);
  writer.Write(writer.Image(2, 300));
  ASSERT_EQ(NextFrame(&source, &frame), FrameStatus::kFrame);
  EXPECT_EQ(frame.sequence, 2u);
  EXPECT_EQ(frame.data[0], 300);
  EXPECT_EQ(source.stats().frames, 2u);
  EXPECT_EQ(source.stats().repeated, 1u);
}

TEST(DdsDepthSource, MalformedSampleIsSkippedAndCounted) {
  const std::uint32_t domain = UniqueDomain(3);
  DdsDepthSource source(Options(domain));
  TestWriter writer(domain);
  AwaitMatch(source, writer);
  DepthImageMsg bad = writer.Image(1, 100);
  bad.data._length = 11;  // width * height is 12
  writer.Write(bad);
  DepthFrame frame;
  bool delivered = false;
  EXPECT_TRUE(Eventually([&] {
    delivered = delivered || source.WaitFrame(kPollNs, &frame) == FrameStatus::kFrame;
    return source.stats().invalid == 1;
  }));
  EXPECT_FALSE(delivered);
  EXPECT_STREQ(source.last_rejection(), "data length is not width * height");
  writer.Write(writer.Image(2, 100));
  ASSERT_EQ(NextFrame(&source, &frame), FrameStatus::kFrame);
  EXPECT_EQ(frame.sequence, 2u);
  EXPECT_EQ(frame.data.size(), 12u);
}

TEST(DdsDepthSource, FrameOfAnotherSizeThanConfiguredIsInvalid) {
  const std::uint32_t domain = UniqueDomain(4);
  DdsDepthOptions options = Options(domain);
  options.width = 424;
  options.height = 240;
  DdsDepthSource source(options);
  TestWriter writer(domain);
  AwaitMatch(source, writer);
  writer.Write(writer.Image(1, 100));  // 4x3
  DepthFrame frame;
  EXPECT_TRUE(Eventually([&] {
    EXPECT_NE(source.WaitFrame(kPollNs, &frame), FrameStatus::kFrame);
    return source.stats().invalid == 1;
  }));
  EXPECT_STREQ(source.last_rejection(), "frame size differs from the configured width x height");
}

TEST(DdsDepthSource, NoWriterIsDisconnectedAndWritersLostAndRegainedAreCounted) {
  const std::uint32_t domain = UniqueDomain(5);
  DdsDepthSource source(Options(domain));
  DepthFrame frame;
  EXPECT_EQ(source.WaitFrame(0, &frame), FrameStatus::kDisconnected);
  auto writer = std::make_unique<TestWriter>(domain);
  AwaitMatch(source, *writer);
  EXPECT_EQ(source.WaitFrame(0, &frame), FrameStatus::kTimeout);  // a writer, but nothing new
  writer.reset();
  EXPECT_TRUE(Eventually([&] { return source.WaitFrame(kPollNs, &frame) == FrameStatus::kDisconnected; }));
  EXPECT_EQ(source.stats().disconnects, 1u);
  EXPECT_EQ(source.stats().reconnects, 0u);
  writer = std::make_unique<TestWriter>(domain);
  EXPECT_TRUE(Eventually([&] { return source.WaitFrame(kPollNs, &frame) == FrameStatus::kTimeout; }));
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_EQ(source.stats().disconnects, 1u);
}

TEST(DdsDepthSource, InconsistentExpectedSizeIsRefused) {
  DdsDepthOptions options = Options(UniqueDomain(6));
  options.width = 424;
  EXPECT_THROW(DdsDepthSource source(options), CameraError);
}

}  // namespace
}  // namespace burrow::drivers::camera

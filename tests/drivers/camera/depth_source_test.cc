// Frame value types, sequence tracking and DDS sample validation (no DDS needed for the latter).
#include "drivers/camera/depth_source.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/camera/dds_depth_source.h"
#include "drivers/camera/depth_frame.h"

namespace burrow::drivers::camera {
namespace {

TEST(SequenceTracker, DeliversIncreasingSequencesWithoutCountingGaps) {
  SequenceTracker tracker;
  SourceStats stats;
  EXPECT_TRUE(tracker.Accept(7, &stats));
  EXPECT_TRUE(tracker.Accept(8, &stats));
  EXPECT_TRUE(tracker.Accept(9, &stats));
  EXPECT_EQ(stats.frames, 3u);
  EXPECT_EQ(stats.gaps, 0u);
  EXPECT_EQ(stats.repeated, 0u);
  EXPECT_EQ(tracker.last(), 9u);
}

TEST(SequenceTracker, RepeatedSequenceIsDroppedAndCounted) {
  SequenceTracker tracker;
  SourceStats stats;
  ASSERT_TRUE(tracker.Accept(3, &stats));
  EXPECT_FALSE(tracker.Accept(3, &stats));
  EXPECT_FALSE(tracker.Accept(3, &stats));
  EXPECT_EQ(stats.repeated, 2u);
  EXPECT_EQ(stats.frames, 1u);
  EXPECT_TRUE(tracker.Accept(4, &stats));
}

TEST(SequenceTracker, JumpCountsOneGapAndTheMissedFrames) {
  SequenceTracker tracker;
  SourceStats stats;
  tracker.Accept(1, &stats);
  EXPECT_TRUE(tracker.Accept(5, &stats));
  EXPECT_TRUE(tracker.Accept(7, &stats));
  EXPECT_EQ(stats.gaps, 2u);
  EXPECT_EQ(stats.missed, 4u);  // 2, 3, 4 and 6
}

TEST(SequenceTracker, BackwardsSequenceIsARestartedSenderAndDelivered) {
  SequenceTracker tracker;
  SourceStats stats;
  tracker.Accept(40, &stats);
  EXPECT_TRUE(tracker.Accept(1, &stats));
  EXPECT_EQ(stats.restarts, 1u);
  EXPECT_FALSE(tracker.Accept(1, &stats));  // and tracking continues from the restart
  EXPECT_TRUE(tracker.Accept(2, &stats));
  EXPECT_EQ(stats.gaps, 0u);
}

TEST(DepthFrame, FillingWithinTheReservedCapacityKeepsTheBuffer) {
  DepthFrame frame;
  ReserveFrame(CameraIntrinsics{424, 240, 1, 1, 0, 0}, &frame);
  const std::uint16_t* buffer = frame.data.data();
  const std::vector<std::uint16_t> pixels(424 * 240, 1234);
  frame.data.assign(pixels.begin(), pixels.end());
  EXPECT_EQ(frame.data.data(), buffer);  // no reallocation
  EXPECT_GE(frame.data.capacity(), pixels.size());
}

TEST(Intrinsics, ProblemsNameTheBadValue) {
  const CameraIntrinsics good{424, 240, 223.4, 223.4, 212.0, 120.0};
  EXPECT_EQ(IntrinsicsProblem(good), "");
  CameraIntrinsics k = good;
  k.width = 0;
  EXPECT_NE(IntrinsicsProblem(k).find("size 0x240"), std::string::npos) << IntrinsicsProblem(k);
  k = good;
  k.fy = std::nan("");
  EXPECT_NE(IntrinsicsProblem(k).find("fy = nan"), std::string::npos) << IntrinsicsProblem(k);
  k = good;
  k.fx = -1.0;
  EXPECT_NE(IntrinsicsProblem(k).find("fx = -1"), std::string::npos) << IntrinsicsProblem(k);
  k = good;
  k.cy = std::numeric_limits<double>::infinity();
  EXPECT_NE(IntrinsicsProblem(k).find("cy = inf"), std::string::npos) << IntrinsicsProblem(k);
  EXPECT_EQ(DepthUnitProblem(0.001), "");
  EXPECT_NE(DepthUnitProblem(0.0), "");
  EXPECT_NE(DepthUnitProblem(std::nan("")), "");
}

// A valid 4x3 DepthImage over `pixels` (which must outlive it).
DepthImageMsg Image(std::vector<std::uint16_t>* pixels) {
  DepthImageMsg msg{};
  msg.seq = 1;
  msg.width = 4;
  msg.height = 3;
  msg.fx = msg.fy = 2.0;
  msg.cx = 2.0;
  msg.cy = 1.5;
  msg.depth_unit = 0.001;
  std::strncpy(msg.encoding, kDepthEncodingZ16, sizeof(msg.encoding) - 1);
  pixels->assign(12, 1000);
  msg.data._buffer = pixels->data();
  msg.data._length = msg.data._maximum = 12;
  return msg;
}

TEST(DepthImageProblem, AcceptsAWellFormedImage) {
  std::vector<std::uint16_t> pixels;
  const DepthImageMsg msg = Image(&pixels);
  EXPECT_EQ(DepthImageProblem(msg, 0, 0), nullptr);
  EXPECT_EQ(DepthImageProblem(msg, 4, 3), nullptr);
}

TEST(DepthImageProblem, RejectsEachMalformedField) {
  std::vector<std::uint16_t> pixels;
  const auto problem = [&](void (*spoil)(DepthImageMsg*), int expected_width = 0, int expected_height = 0) {
    DepthImageMsg msg = Image(&pixels);
    spoil(&msg);
    const char* text = DepthImageProblem(msg, expected_width, expected_height);
    return std::string(text == nullptr ? "" : text);
  };
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->data._length = 11; }), "data length is not width * height");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->width = 0; }), "width or height outside 1..4096 px");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->height = 5000; }), "width or height outside 1..4096 px");
  EXPECT_EQ(problem([](DepthImageMsg* m) { std::strcpy(m->encoding, "rgb8"); }), "encoding is not z16");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->depth_unit = std::nan(""); }),
            "depth_unit is not finite and positive");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->depth_unit = 0.0; }), "depth_unit is not finite and positive");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->fx = 0.0; }), "fx or fy is not finite and positive");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->fy = std::numeric_limits<double>::infinity(); }),
            "fx or fy is not finite and positive");
  EXPECT_EQ(problem([](DepthImageMsg* m) { m->cx = std::nan(""); }), "cx or cy is not finite");
  EXPECT_EQ(problem([](DepthImageMsg*) {}, 424, 240),
            "frame size differs from the configured width x height");
}

}  // namespace
}  // namespace burrow::drivers::camera

// burrow-sim's real-time render thread: frames of the offered instants, in order, none while busy.
#include "sim_bridge/internal/depth_render_thread.h"

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "shipped_scenarios.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::sim::internal {
namespace {

// The pipe seen from just before its entrance, a small noiseless frame, the robot collapsing (no
// torque) so every instant looks different.
Scenario SmallPipeView() {
  Scenario scenario = testing::PipeScenario();
  scenario.robot.spawn_x = -0.5;
  scenario.camera.width = 106;
  scenario.camera.height = 60;
  return scenario;
}

struct Delivered {
  double time;
  std::vector<std::uint16_t> depth_mm;
};

TEST(DepthRenderThread, DeliversEachOfferedInstantAsItsSynchronousRender) {
  SimRobot reference(SmallPipeView());
  SimRobot robot(SmallPipeView());
  std::vector<Delivered> delivered;
  delivered.reserve(8);
  DepthRenderThread renderer(&robot, [&](const DepthCamera& camera, double time) {
    delivered.push_back({time, camera.depth_mm()});
  });
  std::vector<Delivered> expected;
  for (int frame = 0; frame < 4; ++frame) {
    // Stop() waits for the frame in flight; until the last one, spin until the thread is idle.
    while (!renderer.Offer()) std::this_thread::yield();
    expected.push_back({reference.data()->time, reference.RenderDepth(reference.data()).depth_mm()});
    robot.Step(50);
    reference.Step(50);
  }
  renderer.Stop();
  ASSERT_EQ(delivered.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(delivered[i].time, expected[i].time) << i;
    EXPECT_EQ(delivered[i].depth_mm, expected[i].depth_mm) << i;
  }
  EXPECT_NE(delivered.front().depth_mm, delivered.back().depth_mm);
}

TEST(DepthRenderThread, WhileAFrameIsBeingDeliveredOfferCapturesNothing) {
  SimRobot robot(SmallPipeView());
  std::atomic<bool> entered{false}, release{false};
  std::vector<double> times;
  times.reserve(8);
  DepthRenderThread renderer(&robot, [&](const DepthCamera&, double time) {
    times.push_back(time);
    entered.store(true);
    while (!release.load()) std::this_thread::yield();
  });
  ASSERT_TRUE(renderer.Offer());
  while (!entered.load()) std::this_thread::yield();
  robot.Step(10);
  ASSERT_TRUE(tools::AllocationCounter::Works());
  {
    tools::AllocationCounter counter;
    EXPECT_FALSE(renderer.Offer()) << "the previous frame is still being delivered";
    EXPECT_EQ(counter.count(), 0);
  }
  release.store(true);
  renderer.Stop();
  ASSERT_EQ(times.size(), 1u);  // the refused instant was not rendered later either
  EXPECT_EQ(times[0], 0.0);
}

TEST(DepthRenderThread, StopDeliversAFramePendingBeforeIt) {
  SimRobot robot(SmallPipeView());
  int frames = 0;
  DepthRenderThread renderer(&robot, [&](const DepthCamera&, double) { ++frames; });
  {
    tools::AllocationCounter counter;
    ASSERT_TRUE(renderer.Offer());
    EXPECT_EQ(counter.count(), 0);
  }
  renderer.Stop();
  EXPECT_EQ(frames, 1);
  renderer.Stop();  // idempotent
  EXPECT_EQ(frames, 1);
}

}  // namespace
}  // namespace burrow::sim::internal

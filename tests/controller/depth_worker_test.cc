// DepthWorker against real recordings (DepthRecorder writes them, ReplayDepthSource plays them):
// start-up checks, the stage rate, the reset after a gap, and the hand-over to the loop.
#include "controller/depth_worker.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/robot_model.h"
#include "drivers/camera/depth_recording.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"
#include "tests/drivers/camera/temp_dir.h"
#include "tests/policy/probe_bundles.h"
#include "tests/support/thrown_message.h"

namespace burrow::controller {
namespace {

namespace camera = drivers::camera;

using ::burrow::test_support::ThrownMessage;
using policy::testing::Robot;

// The depth probe bundle of probe_bundles.h (10 Hz, a 12 x 8 camera) with a 63 deg field of view:
// its `runs` output counts the frames it processed.
std::string ProbeBundle() {
  return policy::testing::WriteProbeBundle(
      "worker_", policy::testing::DepthProbeBody(0.0, ", horizontal_fov_deg: 63.0"));
}

camera::CameraIntrinsics Camera(int width, int height, double hfov_deg) {
  camera::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = width / (2.0 * std::tan(hfov_deg * M_PI / 360.0));
  k.cx = width / 2.0;
  k.cy = height / 2.0;
  return k;
}

// Writes a recording of frames captured at `times_s` (metres = 0.5 + 0.1 * index everywhere).
void Record(const std::string& dir, const camera::CameraIntrinsics& k, const std::vector<double>& times_s) {
  camera::DepthRecorder recorder(dir, k, 0.001, "test");
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    camera::DepthFrame frame;
    frame.intrinsics = k;
    frame.sequence = i + 1;
    frame.capture_time_ns = static_cast<std::int64_t>(times_s[i] * 1e9);
    frame.receive_time_ns = frame.capture_time_ns + 1000000;
    frame.data.assign(static_cast<std::size_t>(k.width) * k.height,
                      static_cast<std::uint16_t>(500 + 100 * i));
    while (!recorder.Record(frame)) {
    }  // the writer thread frees a slot
  }
}

class DepthWorkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    runtime_ =
        std::make_unique<policy::PolicyRuntime>(policy::LoadPolicyBundle(ProbeBundle(), Robot()), Robot());
  }
  // Replays `times_s` as fast as possible through a worker on the frames' capture times.
  void Replay(const std::vector<double>& times_s, const camera::CameraIntrinsics& k) {
    Record(temp_ / "recording", k, times_s);
    source_ = std::make_unique<camera::ReplayDepthSource>(temp_ / "recording", camera::ReplaySpeed::kMaximum);
    worker_ =
        std::make_unique<DepthWorker>(source_.get(), runtime_->depth_stage(), DepthClock::kCaptureTime, 1.0);
  }
  float Runs(const policy::DepthSnapshot& s) {
    return s.values[runtime_->depth_stage()->FindSlot("encoder", "runs")->offset];
  }

  camera::testing::ScopedTempDir temp_;
  std::unique_ptr<policy::PolicyRuntime> runtime_;
  std::unique_ptr<camera::ReplayDepthSource> source_;
  std::unique_ptr<DepthWorker> worker_;
};

TEST_F(DepthWorkerTest, FirstFramePublishesASnapshot) {
  Replay({0.0, 0.1}, Camera(12, 8, 63.0));
  policy::DepthSnapshot snapshot;
  EXPECT_EQ(worker_->ReadLatest(&snapshot), 0u) << "nothing before the first frame";
  worker_->WaitFirstFrame(2.0);
  ASSERT_NE(worker_->ReadLatest(&snapshot), 0u);
  EXPECT_EQ(snapshot.frame_sequence, 1u);
  EXPECT_EQ(snapshot.capture_time_ns, 0);
  EXPECT_EQ(Runs(snapshot), 1.0f);
  EXPECT_NEAR(snapshot.values[runtime_->depth_stage()->FindSlot("encoder", "pixels")->offset],
              0.5 / 2.0 - 0.5, 1e-6);
}

TEST_F(DepthWorkerTest, ACameraOfAnotherFieldOfViewIsRefusedAtStart) {
  Replay({0.0}, Camera(12, 8, 87.0));
  const std::string what = ThrownMessage<std::runtime_error>([&] { worker_->WaitFirstFrame(2.0); });
  EXPECT_NE(what.find("replay"), std::string::npos) << what;  // names the source
  EXPECT_NE(what.find("field of view"), std::string::npos) << what;
}

TEST_F(DepthWorkerTest, NoFrameIsAClearStartError) {
  Replay({}, Camera(12, 8, 63.0));
  const std::string message = ThrownMessage<std::runtime_error>([&] { worker_->WaitFirstFrame(0.5); });
  EXPECT_NE(message.find("no depth frame"), std::string::npos) << message;
}

TEST_F(DepthWorkerTest, FramesFasterThanTheStageRateAreCountedNotProcessed) {
  std::vector<double> times;
  for (int k = 0; k < 10; ++k) times.push_back(k / 30.0);  // 30 fps for a 10 Hz stage
  Replay(times, Camera(12, 8, 63.0));
  worker_->WaitFirstFrame(2.0);
  worker_->PollInline();
  policy::DepthSnapshot snapshot;
  worker_->ReadLatest(&snapshot);
  EXPECT_EQ(source_->stats().frames, 10u);
  EXPECT_EQ(worker_->counters().processed.load(), 4u);  // 0, 0.1, 0.2, 0.3 s
  EXPECT_EQ(worker_->counters().not_due.load(), 6u);
  EXPECT_EQ(snapshot.frame_sequence, 10u);
  EXPECT_EQ(Runs(snapshot), 4.0f);
}

TEST_F(DepthWorkerTest, AStreamResumingAfterAGapStartsFromResetState) {
  Replay({0.0, 0.1, 0.2, 1.5, 1.6}, Camera(12, 8, 63.0));  // 1.3 s gap > the 1 s reset gap
  worker_->WaitFirstFrame(2.0);
  worker_->PollInline();
  policy::DepthSnapshot snapshot;
  worker_->ReadLatest(&snapshot);
  EXPECT_EQ(worker_->counters().resets.load(), 1u);
  EXPECT_EQ(Runs(snapshot), 2.0f) << "the recurrent count restarted at the 1.5 s frame";
}

TEST_F(DepthWorkerTest, TheThreadHandsEveryDueFrameToTheLoop) {
  Replay({0.0, 0.1, 0.2, 0.3}, Camera(12, 8, 63.0));
  worker_->WaitFirstFrame(2.0);
  worker_->Start();
  policy::DepthSnapshot snapshot;
  for (int i = 0; i < 2000 && snapshot.frame_sequence != 4u; ++i) {
    worker_->ReadLatest(&snapshot);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  worker_->Stop();
  EXPECT_EQ(snapshot.frame_sequence, 4u);
  EXPECT_EQ(Runs(snapshot), 4.0f);
}

}  // namespace
}  // namespace burrow::controller

// The depth part of a policy bundle: the `depth:` block and depth.image bindings, the split of
// stages between the depth thread and the loop, DepthStage's rate and reset, and the hand-over of
// its outputs to PolicyRuntime.
#include "policy/depth_stage.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/yaml_reader.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"
#include "tests/policy/probe_bundles.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy {
namespace {

const std::string kSource = BURROW_SOURCE_DIR;
const std::string kReferenceStudent = std::string(BURROW_BINARY_DIR) + "/policies/go2_pipe_student_reference";

using testing::Robot;
// The depth probe bundle's pieces and the probe graphs (probe_bundles.h), for bundles that vary one.
using testing::DepthProbeBlock;
using testing::DepthProbeStages;
using testing::kDepthProbeObservations;
using testing::kProbeFixtures;

using ::burrow::test_support::ThrownMessage;

// A probe bundle with `body` after the shared header and the action line.
std::string WriteBundle(const std::string& body) {
  return testing::WriteProbeBundle("depth_", "action: {from: actor.actions, scale: 1.0, clip: 100}\n" + body);
}

// The depth probe bundle itself.
std::string LoadBundleDir() { return testing::WriteProbeBundle("depth_", testing::DepthProbeBody(1.0)); }

std::string LoadError(const std::string& body) {
  return ThrownMessage<common::ConfigError>([&] { LoadPolicyBundle(WriteBundle(body), Robot()); });
}

// A frame of `metres` everywhere (mm counts), as the camera delivers it.
struct Frame {
  std::vector<std::uint16_t> counts = std::vector<std::uint16_t>(8 * 12);
  DepthImageView view;
  Frame(double metres, std::uint64_t sequence, double time_s) {
    for (std::size_t i = 0; i < counts.size(); ++i)
      counts[i] = static_cast<std::uint16_t>(std::lround((metres + 0.01 * (i % 12)) * 1000.0));
    view.counts = counts.data();
    view.width = 12;
    view.height = 8;
    view.depth_unit_m = 0.001;
    view.sequence = sequence;
    view.capture_time_ns = static_cast<std::int64_t>(time_s * 1e9);
  }
};

float Normalised(double metres) { return static_cast<float>(std::min(2.0, metres) / 2.0 - 0.5); }

TEST(DepthBundleTest, StagesReadingTheImageRunOnTheDepthThread) {
  const PolicyBundle b = LoadPolicyBundle(LoadBundleDir(), Robot());
  ASSERT_TRUE(b.has_depth);
  EXPECT_EQ(b.depth.camera_width, 12);
  EXPECT_EQ(b.depth.interpolation, DepthInterpolation::kNearest);
  EXPECT_EQ(b.depth.invalid_fill, InvalidFill::kFarClip);
  ASSERT_EQ(b.stages.size(), 2u);
  EXPECT_TRUE(b.stages[0].on_depth_thread);
  EXPECT_DOUBLE_EQ(b.stages[0].rate_hz, 10.0);
  EXPECT_FALSE(b.stages[1].on_depth_thread);
  EXPECT_DOUBLE_EQ(b.stages[1].rate_hz, 50.0);
}

TEST(DepthBundleTest, TheDepthImageNeedsADepthBlock) {
  EXPECT_NE(
      LoadError(kDepthProbeObservations + DepthProbeStages()).find("'depth.image' needs a depth: block"),
      std::string::npos);
}

TEST(DepthBundleTest, ADepthStageCannotReadLoopObservations) {
  const std::string stages =
      "stages:\n  - name: actor\n    model: " + kProbeFixtures +
      "/slice_probe_15.onnx\n    inputs: {obs: observation.policy, depth: depth.image}\n";
  const std::string error = LoadError(DepthProbeBlock() +
                                      "observations:\n  - name: policy\n    terms:\n"
                                      "      - {type: constant, values: [0, 0, 0]}\n" +
                                      stages);
  EXPECT_NE(error.find("stages[0].inputs"), std::string::npos) << error;
  EXPECT_NE(error.find("cannot also read 'observation.policy'"), std::string::npos) << error;
}

TEST(DepthBundleTest, TheActionMustComeFromALoopStage) {
  const std::string dir = testing::WriteProbeBundle(
      "depth_", "action: {from: encoder.pixels, scale: 1.0, clip: 100}\n" + DepthProbeBlock() +
                    kDepthProbeObservations + DepthProbeStages());
  const std::string message = ThrownMessage<common::ConfigError>([&] { LoadPolicyBundle(dir, Robot()); });
  EXPECT_NE(message.find("action.from: stage 'encoder' runs on the depth thread"), std::string::npos)
      << message;
}

TEST(DepthBundleTest, DepthBlockMistakesNameTheKey) {
  const std::string rest = kDepthProbeObservations + DepthProbeStages();
  EXPECT_NE(LoadError("depth:\n  camera: {width: 12, height: 8}\n  crop: {left: 6, right: 6}\n"
                      "  size: {height: 8, width: 12}\n  clip_m: [0, 2]\n" +
                      rest)
                .find("depth.crop: left + right leaves no columns"),
            std::string::npos);
  EXPECT_NE(LoadError("depth:\n  camera: {width: 12, height: 8}\n  size: {height: 8, width: 12}\n"
                      "  clip_m: [2, 1]\n" +
                      rest)
                .find("depth.clip_m"),
            std::string::npos);
  const std::string bad_interpolation = LoadError(
      "depth:\n  camera: {width: 12, height: 8}\n  size: {height: 8, width: 12}\n"
      "  clip_m: [0, 2]\n  interpolation: cubic\n" +
      rest);
  EXPECT_NE(bad_interpolation.find("depth.interpolation"), std::string::npos) << bad_interpolation;
  EXPECT_NE(bad_interpolation.find("area"), std::string::npos) << bad_interpolation;  // lists the choices
  EXPECT_NE(LoadError("depth:\n  camera: {width: 12, height: 8}\n  size: {height: 8, width: 12}\n"
                      "  clip_m: [0, 2]\n  smoothing: 0.5\n" +
                      rest)
                .find("depth.smoothing: unknown key"),
            std::string::npos);
  EXPECT_NE(LoadError(DepthProbeBlock() + kDepthProbeObservations +
                      "stages:\n  - name: encoder\n    model: " + kProbeFixtures +
                      "/depth_probe.onnx\n    inputs: {depth: depth.picture}\n")
                .find("the depth input is 'depth.image'"),
            std::string::npos);
}

class DepthStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bundle_ = LoadPolicyBundle(LoadBundleDir(), Robot());
    stage_ = std::make_unique<DepthStage>(bundle_);
  }
  PolicyBundle bundle_;
  std::unique_ptr<DepthStage> stage_;
  DepthSnapshot snapshot_;
};

TEST_F(DepthStageTest, PublishesEveryNonRecurrentOutput) {
  ASSERT_EQ(stage_->slots().size(), 2u);
  const DepthOutputSlot* pixels = stage_->FindSlot("encoder", "pixels");
  const DepthOutputSlot* runs = stage_->FindSlot("encoder", "runs");
  ASSERT_TRUE(pixels && runs);
  EXPECT_EQ(pixels->size, 12);
  EXPECT_EQ(runs->size, 1);
  EXPECT_EQ(stage_->FindSlot("encoder", "runs_out"), nullptr);  // recurrent state stays inside
  EXPECT_EQ(stage_->FindSlot("actor", "actions"), nullptr);     // a loop stage
}

TEST_F(DepthStageTest, ProcessFeedsThePreprocessedFrameAndStampsTheSnapshot) {
  Frame frame(1.0, 7, 0.5);
  ASSERT_EQ(stage_->Process(frame.view, &snapshot_), DepthStatus::kOk);
  const DepthOutputSlot& pixels = *stage_->FindSlot("encoder", "pixels");
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(snapshot_.values[pixels.offset + i], Normalised(1.0 + 0.01 * i), 1e-6) << i;
  EXPECT_EQ(snapshot_.values[stage_->FindSlot("encoder", "runs")->offset], 1.0f);
  EXPECT_EQ(snapshot_.frame_sequence, 7u);
  EXPECT_EQ(snapshot_.capture_time_ns, frame.view.capture_time_ns);
  EXPECT_FLOAT_EQ(snapshot_.valid_fraction, 1.0f);
  EXPECT_GT(snapshot_.compute_ns, 0);
  EXPECT_EQ(snapshot_.frames_processed, 1u);
}

TEST_F(DepthStageTest, RunsAtMostAtTheStageRate) {
  // A 30 fps camera in front of a 10 Hz stage: frames 0, 3, 6 (0, 100, 200 ms) are due.
  std::vector<int> due;
  for (int k = 0; k < 7; ++k) {
    Frame frame(1.0, k + 1, k / 30.0);
    if (!stage_->Due(frame.view.capture_time_ns)) continue;
    due.push_back(k);
    ASSERT_EQ(stage_->Process(frame.view, &snapshot_), DepthStatus::kOk);
  }
  EXPECT_EQ(due, (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(snapshot_.values[stage_->FindSlot("encoder", "runs")->offset], 3.0f);
}

TEST_F(DepthStageTest, ResetRequestZeroesTheRecurrentStateBeforeTheNextFrame) {
  for (int k = 0; k < 3; ++k) stage_->Process(Frame(1.0, k + 1, k * 0.1).view, &snapshot_);
  const int runs = stage_->FindSlot("encoder", "runs")->offset;
  EXPECT_EQ(snapshot_.values[runs], 3.0f);
  stage_->RequestReset();
  EXPECT_TRUE(stage_->Due(Frame(1.0, 4, 0.31).view.capture_time_ns));  // a reset frame is always due
  stage_->Process(Frame(1.0, 4, 0.31).view, &snapshot_);
  EXPECT_EQ(snapshot_.values[runs], 1.0f);
}

TEST_F(DepthStageTest, AFrameOfAnotherSizeIsRefusedAndTheSnapshotKept) {
  stage_->Process(Frame(1.0, 1, 0.0).view, &snapshot_);
  Frame wrong(1.5, 2, 0.2);
  wrong.view.width = 6;
  wrong.view.height = 16;
  EXPECT_EQ(stage_->Process(wrong.view, &snapshot_), DepthStatus::kBadFrame);
  EXPECT_EQ(snapshot_.frame_sequence, 1u);
  EXPECT_EQ(snapshot_.frames_processed, 1u);
}

TEST_F(DepthStageTest, CameraCheckNamesTheMismatch) {
  EXPECT_EQ(stage_->CheckCamera(12, 8, 10.0), "");
  EXPECT_NE(stage_->CheckCamera(424, 240, 223.0), "");
}

TEST_F(DepthStageTest, ProcessDoesNotAllocate) {
  Frame frame(1.0, 1, 0.0);
  stage_->Process(frame.view, &snapshot_);
  ASSERT_TRUE(tools::AllocationCounter::Works());
  tools::AllocationCounter counter;
  for (int k = 1; k < 20; ++k) {
    frame.view.capture_time_ns += 100000000;
    stage_->Due(frame.view.capture_time_ns);
    stage_->Process(frame.view, &snapshot_);
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(DepthRuntimeTest, LoopStagesSeeTheLatestHandedOverSnapshot) {
  PolicyRuntime runtime(LoadPolicyBundle(LoadBundleDir(), Robot()), Robot());
  ASSERT_NE(runtime.depth_stage(), nullptr);
  DepthSnapshot snapshot;
  ASSERT_EQ(runtime.depth_stage()->Process(Frame(0.5, 1, 0.0).view, &snapshot), DepthStatus::kOk);
  *runtime.depth_input() = snapshot;  // what the loop does with the SeqLock's copy

  common::RobotState state;
  common::JointCommand command;
  ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
  // actions = observation[0:12] = the probe's pixels; q = default + action (scale 1).
  const std::array<double, 3> defaults = {0.0, 0.8, -1.5};
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(command.q[i], defaults[i % 3] + Normalised(0.5 + 0.01 * i), 1e-6) << i;

  // Until a new snapshot is handed over, the loop holds the old one.
  runtime.depth_stage()->Process(Frame(1.5, 2, 0.1).view, &snapshot);
  ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
  EXPECT_NEAR(command.q[0], Normalised(0.5), 1e-6);
  *runtime.depth_input() = snapshot;
  ASSERT_EQ(runtime.Step(state, {}, &command), StepStatus::kOk);
  EXPECT_NEAR(command.q[0], Normalised(1.5), 1e-6);
}

TEST(DepthRuntimeTest, ThePolicyWithoutDepthHasNoDepthStage) {
  PolicyRuntime runtime(LoadPolicyBundle(kSource + "/config/policies/go2_robot_lab", Robot()), Robot());
  EXPECT_EQ(runtime.depth_stage(), nullptr);
}

TEST(ReferenceStudentTest, LoadsAndRunsEndToEndWithoutAllocating) {
  PolicyRuntime runtime(LoadPolicyBundle(kReferenceStudent, Robot()), Robot());
  DepthStage* stage = runtime.depth_stage();
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(stage->CheckCamera(424, 240, 424 / (2.0 * std::tan(87.0 * M_PI / 360.0))), "");
  EXPECT_EQ(stage->FindSlot("encoder", "latent")->size, 32);

  std::vector<std::uint16_t> counts(424 * 240);
  for (std::size_t i = 0; i < counts.size(); ++i)
    counts[i] = static_cast<std::uint16_t>(300 + (i * 7919) % 2500);
  DepthImageView view;
  view.counts = counts.data();
  view.width = 424;
  view.height = 240;
  common::RobotState state;
  for (int i = 0; i < 12; ++i) state.q[i] = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? 0.8 : -1.5);
  common::JointCommand command;
  DepthSnapshot snapshot;
  ASSERT_EQ(stage->Process(view, &snapshot), DepthStatus::kOk);
  *runtime.depth_input() = snapshot;
  ASSERT_EQ(runtime.Step(state, {0.3, 0.0, 0.0}, &command), StepStatus::kOk);

  ASSERT_TRUE(tools::AllocationCounter::Works());
  tools::AllocationCounter counter;
  for (int k = 1; k <= 10; ++k) {
    view.capture_time_ns = k * 100000000LL;
    view.sequence = k + 1;
    if (stage->Due(view.capture_time_ns)) {
      ASSERT_EQ(stage->Process(view, &snapshot), DepthStatus::kOk);
    }
    *runtime.depth_input() = snapshot;
    for (int step = 0; step < 5; ++step)
      ASSERT_EQ(runtime.Step(state, {0.3, 0.0, 0.0}, &command), StepStatus::kOk);
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(snapshot.frames_processed, 11u);
  for (double q : command.q) EXPECT_TRUE(std::isfinite(q));
}

}  // namespace
}  // namespace burrow::policy

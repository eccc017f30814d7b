#include "controller/depth_worker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/monotonic_clock.h"
#include "drivers/camera/dds_depth_source.h"
#include "drivers/camera/v4l2_depth_source.h"

namespace burrow::controller {

namespace camera = drivers::camera;

namespace {
constexpr std::int64_t kWaitTimeoutNs = 100000000;  // 0.1 s: how often the thread checks for Stop
}  // namespace

OpenedDepthSource OpenDepthSource(const DeployConfig& config, bool lockstep) {
  const CameraConfig& c = config.camera;
  OpenedDepthSource opened;
  switch (c.source) {
    case CameraSource::kV4l2: {
      camera::V4l2Options options;
      options.device = c.device;
      options.width = c.width;
      options.height = c.height;
      options.fps = c.fps;
      opened.source = std::make_unique<camera::V4l2DepthSource>(options);
      opened.clock = DepthClock::kCaptureTime;  // uvcvideo stamps buffers with CLOCK_MONOTONIC
      break;
    }
    case CameraSource::kDds: {
      camera::DdsDepthOptions options;
      options.participant = DdsParticipantConfig(config);
      options.width = c.width;
      options.height = c.height;
      opened.source = std::make_unique<camera::DdsDepthSource>(options);
      // Lockstep: the loop clock is simulated time, which is what the simulator stamps.
      opened.clock = lockstep ? DepthClock::kCaptureTime : DepthClock::kReceiveTime;
      break;
    }
    case CameraSource::kReplay:
      opened.source = std::make_unique<camera::ReplayDepthSource>(c.device, camera::ReplaySpeed::kRecorded);
      opened.clock = DepthClock::kReceiveTime;
      break;
    case CameraSource::kRealsense:
      throw std::invalid_argument(config.file +
                                  ": camera.source: realsense is not available in this build (librealsense2 "
                                  "was not found at configure time; Debian does not ship it): use v4l2");
    case CameraSource::kNone:
      throw std::invalid_argument(config.file + ": camera.source is none, but the policy needs depth");
  }
  return opened;
}

DepthWorker::DepthWorker(camera::DepthSource* source, policy::DepthStage* stage, DepthClock clock,
                         double reset_gap_s, std::string record_directory)
    : source_(source),
      stage_(stage),
      clock_(clock),
      reset_gap_ns_(static_cast<std::int64_t>(reset_gap_s * 1e9)),
      record_directory_(std::move(record_directory)) {
  const policy::DepthSpec& spec = stage->spec();
  camera::CameraIntrinsics expected;
  expected.width = spec.camera_width;
  expected.height = spec.camera_height;
  camera::ReserveFrame(expected, &frame_);
}

DepthWorker::~DepthWorker() { Stop(); }

void DepthWorker::Start() {
  stop_.store(false);
  thread_ = std::thread([this] { Run(); });
}

void DepthWorker::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void DepthWorker::WaitFirstFrame(double timeout_s) {
  const std::int64_t give_up = common::MonotonicNs() + static_cast<std::int64_t>(timeout_s * 1e9);
  camera::FrameStatus status = camera::FrameStatus::kTimeout;
  while (status != camera::FrameStatus::kFrame) {
    const std::int64_t left = give_up - common::MonotonicNs();
    if (left <= 0 || status == camera::FrameStatus::kEnded) {
      throw std::runtime_error(source_->Describe() + ": no depth frame within " + std::to_string(timeout_s) +
                               " s (last status: " + camera::ToString(status) + ")");
    }
    status = source_->WaitFrame(std::min(left, kWaitTimeoutNs), &frame_);
  }
  const camera::CameraIntrinsics& k = frame_.intrinsics;
  const std::string problem = stage_->CheckCamera(k.width, k.height, k.fx);
  if (!problem.empty()) throw std::runtime_error(source_->Describe() + ": " + problem);
  if (!record_directory_.empty()) {
    recorder_ = std::make_unique<camera::DepthRecorder>(record_directory_, k, frame_.depth_unit_m,
                                                        source_->Describe());
  }
  Handle();
}

void DepthWorker::Run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    const camera::FrameStatus status = source_->WaitFrame(kWaitTimeoutNs, &frame_);
    if (status == camera::FrameStatus::kFrame) Handle();
    if (status == camera::FrameStatus::kEnded) return;
  }
}

void DepthWorker::PollInline() noexcept {
  while (source_->WaitFrame(0, &frame_) == camera::FrameStatus::kFrame) Handle();
}

void DepthWorker::Handle() noexcept {
  if (recorder_) recorder_->Record(frame_);

  const std::int64_t time_ns =
      clock_ == DepthClock::kCaptureTime ? frame_.capture_time_ns : frame_.receive_time_ns;
  if (last_frame_ns_ != 0 && time_ns - last_frame_ns_ > reset_gap_ns_) {
    stage_->RequestReset();  // the stream resumed after a gap: old recurrent state means nothing
    counters_.resets.fetch_add(1, std::memory_order_relaxed);
  }
  last_frame_ns_ = time_ns;
  if (!stage_->Due(time_ns)) {
    counters_.not_due.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  policy::DepthImageView view;
  view.counts = frame_.data.data();
  view.width = frame_.intrinsics.width;
  view.height = frame_.intrinsics.height;
  view.depth_unit_m = frame_.depth_unit_m;
  view.sequence = frame_.sequence;
  view.capture_time_ns = time_ns;
  const policy::DepthStatus status = stage_->Process(view, &working_);
  if (status != policy::DepthStatus::kOk) {
    counters_.stage_errors.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  counters_.processed.fetch_add(1, std::memory_order_relaxed);
  if (working_.valid_fraction <= 0.0f) counters_.all_invalid.fetch_add(1, std::memory_order_relaxed);
  if (working_.compute_ns > counters_.max_compute_ns.load(std::memory_order_relaxed))
    counters_.max_compute_ns.store(working_.compute_ns, std::memory_order_relaxed);
  channel_.Write(working_);
}

}  // namespace burrow::controller

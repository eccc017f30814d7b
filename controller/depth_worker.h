#pragma once
// DepthWorker: the depth thread of burrow-controller. It takes frames from a DepthSource, runs
// the policy's DepthStage on each due frame and hands the resulting DepthSnapshot to the control
// loop through a SeqLock (no locks, no waiting on either side). The loop judges the snapshot by
// its age (ControlCycle: fresh, stale = held, dead = slow to a stop and Stand).
//
// Time: a snapshot's capture time is in the loop's clock — the camera's own timestamp when it is
// CLOCK_MONOTONIC (V4L2) or simulated time (lockstep, where the loop clock is the simulator's),
// otherwise the moment the frame was received.
//
// Threads: Start() runs the worker on its own thread (real time). In lockstep the loop instead
// calls PollInline() at the start of each cycle, so which frame a cycle sees does not depend on
// thread scheduling: burrow-sim publishes the frame of a tick before that tick's LowState.
//
// Start-up: WaitFirstFrame() blocks for the first frame, checks its camera model against the
// policy's depth spec and opens the optional recording with that model, so a missing or wrong
// camera stops the controller before it is ready (never a robot that stands up blind).
//
// Memory model: the frame buffer and snapshot are allocated at construction; handling a frame does
// not allocate (the optional recorder copies into its own preallocated slots).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "common/seqlock.h"
#include "controller/deploy_config.h"
#include "drivers/camera/depth_recording.h"
#include "drivers/camera/depth_source.h"
#include "policy/depth_stage.h"

namespace burrow::controller {

// How long the controller waits for the first camera frame at start-up: a real camera gets a few
// seconds to start streaming; in lockstep burrow-sim publishes a tick's frame before its LowState,
// so the first one is already there.
inline constexpr double kFirstFrameTimeoutS = 5.0;
inline constexpr double kLockstepFirstFrameTimeoutS = 2.0;

enum class DepthClock {
  kCaptureTime,  // the frame's capture_time_ns is in the loop clock (V4L2 monotonic, lockstep sim time)
  kReceiveTime,  // it is not (a real-time burrow-sim, a replay): use the receive time
};

// Counters of the depth thread; read from any thread.
struct DepthWorkerCounters {
  std::atomic<std::uint64_t> frames{0};        // delivered by the source
  std::atomic<std::uint64_t> processed{0};     // preprocessed and run through the stages
  std::atomic<std::uint64_t> not_due{0};       // skipped: faster than the stages' rate
  std::atomic<std::uint64_t> all_invalid{0};   // processed frames without a single valid pixel
  std::atomic<std::uint64_t> stage_errors{0};  // a graph failed or the frame changed size: not published
  std::atomic<std::uint64_t> timeouts{0};      // waits without a frame
  std::atomic<std::uint64_t> disconnects{0};
  std::atomic<std::uint64_t> resets{0};  // depth state reset after a gap longer than the dead age
  std::atomic<std::int64_t> max_compute_ns{0};
};

// The camera source the deploy config names (camera.source, device, width, height, fps; dds.* for
// burrow-sim's topic), and the clock its frames' capture times are in for this run. Throws
// drivers::camera::CameraError or dds::DdsError naming the device and what was tried, or
// std::invalid_argument for a source this build lacks. Not real-time.
struct OpenedDepthSource {
  std::unique_ptr<drivers::camera::DepthSource> source;
  DepthClock clock = DepthClock::kReceiveTime;
};
OpenedDepthSource OpenDepthSource(const DeployConfig& config, bool lockstep);

class DepthWorker {
 public:
  // `source` and `stage` must outlive the worker. `reset_gap_s`: a stream that resumes after a gap
  // this long starts from reset depth state. `record_directory`: if not empty, every frame is
  // recorded there (drivers/camera/depth_recording.h). Not real-time.
  DepthWorker(drivers::camera::DepthSource* source, policy::DepthStage* stage, DepthClock clock,
              double reset_gap_s, std::string record_directory = "");
  ~DepthWorker();
  DepthWorker(const DepthWorker&) = delete;
  DepthWorker& operator=(const DepthWorker&) = delete;

  // Waits up to `timeout_s` for the first frame, checks the camera against the policy, opens the
  // recording and handles the frame. Throws std::runtime_error naming the source and the problem
  // (no frame, a camera the policy was not trained with) or the recorder's error. Not real-time.
  void WaitFirstFrame(double timeout_s);
  // Starts the depth thread (real time). Not real-time.
  void Start();
  // Stops and joins it. Not real-time.
  void Stop();
  // Lockstep: handles every frame that has arrived, on the caller's thread. Allocation-free.
  void PollInline() noexcept;

  // Copies the newest snapshot into *out; leaves it untouched (and returns 0) if there is none.
  // Loop thread; real-time safe.
  std::uint64_t ReadLatest(policy::DepthSnapshot* out) const { return channel_.Read(out); }
  // How many snapshots have been published (ReadLatest's value for the newest). Real-time safe.
  std::uint64_t published() const { return channel_.version(); }

  const DepthWorkerCounters& counters() const { return counters_; }
  // The recording, or nullptr.
  const drivers::camera::DepthRecorder* recorder() const { return recorder_.get(); }
  // The source's description, for logs.
  std::string Describe() const { return source_->Describe(); }

 private:
  void Handle() noexcept;  // the frame in frame_
  void Run();

  drivers::camera::DepthSource* source_;
  policy::DepthStage* stage_;
  DepthClock clock_;
  std::int64_t reset_gap_ns_;
  std::string record_directory_;
  std::unique_ptr<drivers::camera::DepthRecorder> recorder_;

  drivers::camera::DepthFrame frame_;
  policy::DepthSnapshot working_;
  common::SeqLock<policy::DepthSnapshot> channel_;
  DepthWorkerCounters counters_;
  std::int64_t last_frame_ns_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace burrow::controller

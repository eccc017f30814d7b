#pragma once
// DepthStage: the part of a policy that runs on the depth thread — the depth preprocessing of the
// bundle's `depth:` spec and every stage that reads `depth.image` (or only other depth stages),
// such as a convolutional depth encoder. Each camera frame that is due (at most the stages'
// rate_hz) is preprocessed once and fed to the due stages; their outputs are written to a
// DepthSnapshot, which the caller hands to the control loop (PolicyRuntime reads it as the
// latest value of those outputs). docs/depth.md.
//
// Memory model: the constructor loads every graph and allocates everything; Due, Process and
// Reset allocate nothing, take no locks and do no I/O. One thread drives a DepthStage;
// RequestReset may be called from any thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "policy/bundle.h"

namespace burrow::policy {

// What the depth thread publishes per processed frame; trivially copyable, so it can travel
// through a common::SeqLock.
struct DepthSnapshot {
  static constexpr int kCapacity = 1024;  // floats of depth-stage outputs
  std::uint64_t frame_sequence = 0;       // the camera's sequence number of the frame; 0: none yet
  std::int64_t capture_time_ns = 0;       // when the frame was captured, loop clock
  std::int64_t compute_ns = 0;            // preprocessing + graphs for this frame
  float valid_fraction = 0.0f;            // of the region of interest's pixels that had depth
  std::uint32_t frames_processed = 0;     // since construction
  std::array<float, kCapacity> values{};  // the depth stages' outputs, laid out by DepthStage::slots()
};

// Where one depth-stage output sits in DepthSnapshot::values.
struct DepthOutputSlot {
  std::string stage;
  std::string output;
  int offset = 0;
  int size = 0;
};

// One Z16 frame as the camera delivered it.
struct DepthImageView {
  const std::uint16_t* counts = nullptr;  // row-major, height x width; 0 = no depth
  int width = 0;
  int height = 0;
  double depth_unit_m = 0.001;
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;  // loop clock
};

enum class DepthStatus {
  kOk,
  kBadFrame,     // not the spec's camera size, or a depth unit that is not finite and positive
  kEngineError,  // a graph failed to run
};

const char* ToString(DepthStatus status);

class DepthPreprocessor;

class DepthStage {
 public:
  // Loads the bundle's depth stages; throws common::ConfigError naming policy.yaml, the stage and
  // the problem. The bundle must have a depth spec and at least one depth stage, and must outlive
  // this object.
  explicit DepthStage(const PolicyBundle& bundle);
  ~DepthStage();
  DepthStage(const DepthStage&) = delete;
  DepthStage& operator=(const DepthStage&) = delete;

  // "" if a camera of this size and focal length (px) matches the spec, else the reason.
  std::string CheckCamera(int width, int height, double fx) const;

  // Whether a frame captured at `capture_time_ns` should be processed: some stage's period has
  // passed since its last run (every frame for a stage without rate_hz). Real-time safe.
  bool Due(std::int64_t capture_time_ns) const noexcept;

  // Preprocesses `frame`, runs the due stages and writes their outputs, the frame's identity, its
  // valid fraction and the compute time into `out` (other values keep their previous contents).
  // Real-time safe.
  DepthStatus Process(const DepthImageView& frame, DepthSnapshot* out) noexcept;

  // Asks the depth thread to zero recurrent state, smoothing and delay before its next frame (a
  // restarted camera stream). Any thread; real-time safe.
  void RequestReset() noexcept { reset_requested_.store(true, std::memory_order_relaxed); }

  const std::vector<DepthOutputSlot>& slots() const { return slots_; }
  // The slot of `stage`.`output`, or nullptr if that is not a depth-stage output.
  const DepthOutputSlot* FindSlot(const std::string& stage, const std::string& output) const;
  // The last preprocessed image fed to the graphs (output_height x output_width).
  const std::vector<float>& image() const { return image_; }
  const DepthSpec& spec() const { return bundle_.depth; }

 private:
  struct Impl;
  const PolicyBundle& bundle_;
  std::unique_ptr<Impl> impl_;
  std::vector<DepthOutputSlot> slots_;
  std::vector<float> image_;
  std::atomic<bool> reset_requested_{false};
};

}  // namespace burrow::policy

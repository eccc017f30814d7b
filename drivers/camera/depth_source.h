#pragma once
// DepthSource: the one interface every depth camera source implements (V4L2 D435, burrow-sim's DDS
// topic, a replayed recording; a librealsense2 source would be one more implementation, see
// docs/camera.md). The depth stage owns one source and calls WaitFrame on its own thread.
//
// Lifecycle: a source opens its device in the constructor (configure: may throw, may allocate and
// says what it tried); WaitFrame then runs on the depth thread and never throws. Sources are not
// copyable or movable.
//
// New frames only: a frame whose sequence number is not newer than the last one delivered (a frozen
// stream, or a sender repeating itself) is dropped and counted, never handed over twice
// (SequenceTracker).

#include <cstdint>
#include <stdexcept>
#include <string>

#include "drivers/camera/depth_frame.h"

namespace burrow::drivers::camera {

// Every source setup failure (no device, a mode the driver refused, a malformed recording); what()
// is the whole user-facing message and names the device or file.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class FrameStatus {
  kFrame,         // *frame holds a new frame
  kTimeout,       // nothing new within the timeout
  kDisconnected,  // the device (or every sender) is gone; reconnection is tried on later calls
  kEnded,         // the source has no more frames (end of a recording)
};

const char* ToString(FrameStatus status);

// What a source has seen since construction. Plain counters, read from the depth thread.
struct SourceStats {
  std::uint64_t frames = 0;    // delivered
  std::uint64_t repeated = 0;  // dropped: sequence not newer than the last delivered (frozen stream)
  std::uint64_t gaps = 0;      // times the sequence jumped by more than one
  std::uint64_t missed = 0;    // sequence numbers skipped over in those jumps
  std::uint64_t invalid = 0;   // malformed frames skipped (wrong size, encoding, units, driver error)
  std::uint64_t disconnects = 0;
  std::uint64_t reconnects = 0;
  std::uint64_t restarts = 0;  // sequence went backwards: a restarted sender, tracking restarted
};

class DepthSource {
 public:
  DepthSource() = default;
  DepthSource(const DepthSource&) = delete;
  DepthSource& operator=(const DepthSource&) = delete;
  virtual ~DepthSource() = default;

  // Blocks up to `timeout_ns` (0: poll) for the next new frame and fills *frame with it. Depth
  // thread; no allocation once frame->data has the frame's capacity (ReserveFrame).
  virtual FrameStatus WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) = 0;
  // One line for logs and the preflight check, e.g. "v4l2 /dev/video2 'Intel(R) RealSense(TM) Depth
  // Camera 435' 424x240 Z16 @30 fps". Not real-time safe.
  virtual std::string Describe() const = 0;
  // The camera model frames carry (DDS: of the last frame delivered; zero before the first).
  virtual CameraIntrinsics intrinsics() const = 0;
  // Counters so far. Depth thread (or after it stopped).
  virtual SourceStats stats() const = 0;
};

// Decides whether a sequence number is a new frame and counts repeats and gaps into SourceStats.
// Shared by every source, so "frozen" means the same thing for all of them. A sequence equal to
// the last one is a repeat; a smaller one can only come from a restarted sender (V4L2 numbering is
// continued across reopens by the source; a DDS writer's samples arrive in order, so a smaller
// sequence is a new burrow-sim), so it is delivered and counted as a restart.
class SequenceTracker {
 public:
  // True if `sequence` should be delivered; counts it as a frame, repeat, gap or restart.
  bool Accept(std::uint64_t sequence, SourceStats* stats);
  bool has_last() const { return has_last_; }
  std::uint64_t last() const { return last_; }

 private:
  bool has_last_ = false;
  std::uint64_t last_ = 0;
};

}  // namespace burrow::drivers::camera

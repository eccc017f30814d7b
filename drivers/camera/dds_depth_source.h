#pragma once
// DdsDepthSource: depth frames from a DDS topic of DepthImage (depth_image_msg.h), by default
// burrow-sim's simulated D435 on burrow/sim/depth.
//
// Configure (constructor): joins the domain through drivers/dds' Participant (Cyclone configured in
// code for the interface, docs/dds.md) and creates a best-effort KEEP_LAST 1 reader (only the
// newest frame matters; a slow reader never throttles the simulator) and a waitset on its data and
// its matched writers.
//
// WaitFrame (depth thread) waits on the waitset up to the timeout, takes the sample into a scratch
// sample owned by the source (sized at construction for the configured frame size), validates it
// (DepthImageProblem) and copies it into the caller's frame. Nothing is allocated per frame once
// the frame's data has the capacity: Cyclone deserialises into the scratch sample's buffer and grows
// it only for a larger frame. (A loaned take costs one allocation per frame inside Cyclone 0.10.2,
// as the allocation counter shows; hence the owned sample.)
// A malformed sample is counted invalid and skipped; a repeated seq (burrow-sim repeats the current
// frame while it waits for a lockstep answer) is counted and skipped. Capture time is the sender's
// stamp_ns (simulated time for burrow-sim), receive time the monotonic time of the take.
// No matched writer is kDisconnected (at once when the last one leaves, else after the timeout);
// losing every writer counts a disconnect, regaining one a reconnect.

#include <cstdint>
#include <string>

#include "drivers/camera/depth_image_msg.h"
#include "drivers/camera/depth_source.h"
#include "drivers/dds/participant.h"

namespace burrow::drivers::camera {

struct DdsDepthOptions {
  dds::ParticipantConfig participant;  // domain and network interface
  std::string topic = kTopicSimDepth;
  int width = 0;   // px; with height, the frame size samples must have (0: any)
  int height = 0;  // px
};

// Why `msg` is not a usable frame (a static string), or nullptr if it is: size 1..kMaxFrameSide,
// data length = width * height, encoding "z16", finite positive depth unit and focal lengths,
// finite principal point, and the expected size if `expected_width` > 0.
const char* DepthImageProblem(const DepthImageMsg& msg, int expected_width, int expected_height);

class DdsDepthSource final : public DepthSource {
 public:
  // Throws dds::DdsError (interface, Cyclone) or CameraError (options).
  explicit DdsDepthSource(const DdsDepthOptions& options);
  ~DdsDepthSource() override;

  FrameStatus WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) override;
  std::string Describe() const override;
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  SourceStats stats() const override { return stats_; }

  // Why the last invalid sample was skipped ("" if none was). Depth thread.
  const char* last_rejection() const { return last_rejection_; }
  // Writers of the topic currently matched. Any thread.
  std::uint32_t matched_writers() const { return dds::MatchedWriters(reader_.get()); }

 private:
  // Takes what has arrived; true once a new valid frame is in *frame.
  bool TakeNewest(DepthFrame* frame);
  // Counts writers lost and regained; true if the last matched writer has just gone.
  bool UpdateConnection();

  DdsDepthOptions options_;
  dds::Participant participant_;
  dds::Entity topic_;
  dds::Entity reader_;
  dds::Entity waitset_;
  dds::Entity condition_;
  DepthImageMsg scratch_{};  // depth thread only; its data buffer is Cyclone-allocated (dds_alloc)
  bool had_writer_ = false;
  CameraIntrinsics intrinsics_;
  const char* last_rejection_ = "";
  SequenceTracker tracker_;
  SourceStats stats_;
};

}  // namespace burrow::drivers::camera

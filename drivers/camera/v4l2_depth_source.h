#pragma once
// V4l2DepthSource: the D435's depth stream over plain V4L2 (uvcvideo), since Debian ships no
// librealsense2.
//
// Configure (constructor): find the depth node (v4l2_discovery.h; `device: auto` or a path), set
// Z16 at the configured width x height (VIDIOC_S_FMT) and frame rate (VIDIOC_S_PARM) and refuse,
// naming what the driver answered and which Z16 modes it lists, if the driver changes either; map
// `buffers` driver buffers (VIDIOC_REQBUFS, mmap), queue them and start streaming.
//
// WaitFrame (depth thread): poll, then dequeue every filled buffer, keep the newest and queue the
// others back (the depth stage wants the newest frame, not a backlog). The frame's capture time is
// the driver's buffer timestamp when it is CLOCK_MONOTONIC (uvcvideo's is), otherwise the receive
// time. Buffer copies go into the caller's frame (no allocation once reserved); a buffer flagged
// V4L2_BUF_FLAG_ERROR or too short is counted invalid and skipped.
//
// Unplug: ENODEV/EIO from an ioctl, or POLLERR/POLLHUP, reports kDisconnected once, unmaps and
// closes; later calls try to reopen (rescanning for `auto`, since the node number may change) at
// most every reopen_interval_s and return kDisconnected after their timeout while it stays gone.
// Sequence numbers continue across a reopen (the driver restarts its own at 0).
//
// V4L2 does not expose the D435's calibration, so intrinsics and the depth unit come from the
// options; the defaults for a 16:9 mode are D435DefaultIntrinsics (docs/camera.md).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera/depth_frame.h"
#include "drivers/camera/depth_source.h"
#include "drivers/camera/v4l2_discovery.h"

namespace burrow::drivers::camera {

struct V4l2Options {
  std::string device = "auto";                 // "auto": discover under `directory`; else a node path
  std::string directory = "/dev";              // where "auto" looks for video* nodes
  std::string card_filter;                     // non-empty: the node's card name must contain this (any case)
  int width = 424;                             // px; 424x240 is 16:9, the full ~87 deg field of view
  int height = 240;                            // px
  int fps = 30;                                // frames per second
  std::optional<CameraIntrinsics> intrinsics;  // absent: D435DefaultIntrinsics(width, height)
  double depth_unit_m = 0.001;                 // the D435's default depth unit (1 mm per count)
  int buffers = 4;                             // driver buffers to map, 2..32
  double reopen_interval_s = 0.5;              // after an unplug, try to reopen at most this often, s
};

// The D435's horizontal field of view in its 16:9 depth modes (Intel datasheet figure, 87 x 58 deg;
// docs/camera.md).
inline constexpr double kD435HorizontalFovDeg = 87.0;

// Intrinsics of a 16:9 depth mode (1280x720, 848x480, 640x360, 480x270, 424x240, 256x144) derived
// from the 87 deg horizontal field of view: fx = (width / 2) / tan(87 deg / 2), fy = fx (square
// pixels), principal point at the image centre. Throws CameraError for any other aspect ratio
// (4:3 modes such as 640x480 see a narrower field; their intrinsics must be configured).
CameraIntrinsics D435DefaultIntrinsics(int width, int height);

class V4l2DepthSource final : public DepthSource {
 public:
  // Opens and starts the stream. Throws CameraError: no depth node (the message lists every node
  // and why it was rejected), a mode or rate the driver changed, mmap or stream failures; or for
  // invalid options.
  explicit V4l2DepthSource(const V4l2Options& options);
  ~V4l2DepthSource() override;

  FrameStatus WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) override;
  std::string Describe() const override;
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  SourceStats stats() const override { return stats_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };

  // Finds (for auto) and opens the node and starts streaming; throws CameraError.
  void Open();
  void OpenNode(const V4l2Candidate& node);
  // Stops streaming, unmaps and closes (no-op when closed).
  void Close();
  void MarkDisconnected(const std::string& why);
  // Tries Open() (rate-limited); true if the device is back.
  bool TryReopen(std::int64_t now);
  // Dequeues every filled buffer, delivers the newest new one into *frame. kFrame, kTimeout
  // (nothing usable) or kDisconnected.
  FrameStatus DrainBuffers(DepthFrame* frame);

  V4l2Options options_;
  CameraIntrinsics intrinsics_;
  int fd_ = -1;
  std::string path_;  // the open (or last open) node
  std::string card_;
  std::uint32_t bytes_per_line_ = 0;
  std::vector<Buffer> buffers_;
  bool driver_timestamps_ = true;        // the last buffer carried a CLOCK_MONOTONIC timestamp
  std::uint64_t sequence_base_ = 0;      // added to the driver's sequence (which restarts on reopen)
  std::int64_t reopen_interval_ns_ = 0;  // options_.reopen_interval_s
  std::int64_t next_reopen_ns_ = 0;
  std::string disconnect_reason_;
  SequenceTracker tracker_;
  SourceStats stats_;
};

}  // namespace burrow::drivers::camera

#pragma once
// DepthRecorder: an MP4 of the robot's depth view for reports (`burrow-sim --record OUT.mp4`).
// Each frame is colourised (near = warm, far = cold, TURBO colour map over [0, max_range]; pixels
// with no depth are black) and appended with OpenCV's VideoWriter (MPEG-4 part 2, "mp4v") at the
// camera rate, so the video plays in simulated time.
//
// Memory model: the 8-bit and colour images are allocated in the constructor; Write() encodes and
// writes to the file (I/O: burrow-sim calls it between physics steps, never a robot-side loop).

#include <memory>
#include <string>

#include "sim_bridge/depth_camera.h"

namespace burrow::sim {

class DepthRecorder {
 public:
  // Opens `path` for `camera`'s frame size and rate; throws std::runtime_error if OpenCV cannot.
  DepthRecorder(const std::string& path, const DepthCamera& camera);
  ~DepthRecorder();
  DepthRecorder(const DepthRecorder&) = delete;
  DepthRecorder& operator=(const DepthRecorder&) = delete;

  // Appends the camera's last frame.
  void Write(const DepthCamera& camera);
  int frames() const { return frames_; }

 private:
  struct Images;
  std::unique_ptr<Images> images_;
  int frames_ = 0;
};

}  // namespace burrow::sim

#include "drivers/camera/depth_source.h"

namespace burrow::drivers::camera {

const char* ToString(FrameStatus status) {
  switch (status) {
    case FrameStatus::kFrame:
      return "frame";
    case FrameStatus::kTimeout:
      return "timeout";
    case FrameStatus::kDisconnected:
      return "disconnected";
    case FrameStatus::kEnded:
      return "ended";
  }
  return "?";
}

bool SequenceTracker::Accept(std::uint64_t sequence, SourceStats* stats) {
  if (has_last_) {
    if (sequence == last_) {
      ++stats->repeated;
      return false;
    }
    if (sequence < last_) {
      ++stats->restarts;
    } else if (sequence > last_ + 1) {
      ++stats->gaps;
      stats->missed += sequence - last_ - 1;
    }
  }
  has_last_ = true;
  last_ = sequence;
  ++stats->frames;
  return true;
}

}  // namespace burrow::drivers::camera

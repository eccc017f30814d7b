#include "drivers/camera/v4l2_depth_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/monotonic_clock.h"
#include "drivers/camera/internal/v4l2_ioctl.h"

// Z16 is little-endian (kernel doc pixfmt-z16.rst); frames are copied as they are.
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "V4l2DepthSource copies little-endian Z16 buffers verbatim; add a byte swap for this target"
#endif

namespace burrow::drivers::camera {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Aspect ratios within this fraction of 16:9 count as 16:9 (424x240 is 0.6% off).
constexpr double kAspectTolerance = 0.01;
// A negotiated frame rate within this fraction of the requested one is accepted (uvcvideo
// reports 30 fps as 333333 / 10000000 s).
constexpr double kFpsTolerance = 0.01;

std::string Errno() { return std::strerror(errno); }

std::string ModesText(const std::vector<V4l2Mode>& modes) {
  if (modes.empty()) return "none listed";
  std::string text;
  for (const V4l2Mode& m : modes) text += (text.empty() ? "" : ", ") + ModeText(m);
  return text;
}

void CheckOptions(const V4l2Options& o) {
  std::ostringstream problem;
  if (o.width < 1 || o.width > kMaxFrameSide || o.height < 1 || o.height > kMaxFrameSide) {
    problem << "width x height " << o.width << "x" << o.height << " is outside 1.." << kMaxFrameSide;
  } else if (o.fps < 1 || o.fps > 1000) {
    problem << "fps " << o.fps << " is outside 1..1000";
  } else if (o.buffers < 2 || o.buffers > 32) {
    problem << "buffers " << o.buffers << " is outside 2..32";
  } else if (!(o.reopen_interval_s > 0.0)) {
    problem << "reopen_interval_s must be positive";
  } else if (!DepthUnitProblem(o.depth_unit_m).empty()) {
    problem << DepthUnitProblem(o.depth_unit_m);
  } else if (o.intrinsics) {
    const std::string bad = IntrinsicsProblem(*o.intrinsics);
    if (!bad.empty()) {
      problem << "intrinsics: " << bad;
    } else if (o.intrinsics->width != o.width || o.intrinsics->height != o.height) {
      problem << "intrinsics are for " << o.intrinsics->width << "x" << o.intrinsics->height
              << ", the mode is " << o.width << "x" << o.height;
    }
  }
  if (!problem.str().empty()) throw CameraError("v4l2: " + problem.str());
}

}  // namespace

CameraIntrinsics D435DefaultIntrinsics(int width, int height) {
  const double wide = 16.0 * height;
  if (width < 1 || height < 1 || std::fabs(9.0 * width - wide) > kAspectTolerance * wide) {
    std::ostringstream message;
    message << "v4l2: " << width << "x" << height
            << " is not a 16:9 D435 depth mode, so it does not see the full " << kD435HorizontalFovDeg
            << " deg field of view and its intrinsics cannot be derived from it (4:3 modes such as 640x480 "
               "are narrower); configure the camera's intrinsics (fx, fy, cx, cy, e.g. from "
               "`rs-enumerate-devices -c`) or use a 16:9 mode such as 424x240 or 848x480";
    throw CameraError(message.str());
  }
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.cx = width / 2.0;
  k.cy = height / 2.0;
  k.fx = k.cx / std::tan(kD435HorizontalFovDeg * kPi / 360.0);
  k.fy = k.fx;
  return k;
}

V4l2DepthSource::V4l2DepthSource(const V4l2Options& options) : options_(options) {
  CheckOptions(options);
  intrinsics_ =
      options.intrinsics ? *options.intrinsics : D435DefaultIntrinsics(options.width, options.height);
  reopen_interval_ns_ = static_cast<std::int64_t>(options.reopen_interval_s * 1e9);
  buffers_.reserve(static_cast<std::size_t>(options.buffers));
  Open();
}

V4l2DepthSource::~V4l2DepthSource() { Close(); }

void V4l2DepthSource::Open() {
  std::vector<V4l2Candidate> candidates =
      options_.device == "auto" ? QueryV4l2Candidates(options_.directory)
                                : std::vector<V4l2Candidate>{QueryV4l2Candidate(options_.device)};
  const V4l2Selection selection = SelectDepthNode(candidates, options_.card_filter);
  if (selection.chosen < 0) {
    throw CameraError(
        NoDepthNodeMessage(options_.device, options_.directory, options_.card_filter, candidates, selection));
  }
  OpenNode(candidates[selection.chosen]);
}

void V4l2DepthSource::OpenNode(const V4l2Candidate& node) {
  path_ = node.path;
  card_ = node.card;
  const auto fail = [&](const std::string& what) { throw CameraError("v4l2: " + path_ + ": " + what); };
  fd_ = open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) fail("cannot open: " + Errno());
  try {
    const auto w = static_cast<std::uint32_t>(options_.width);
    const auto h = static_cast<std::uint32_t>(options_.height);
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = w;
    format.fmt.pix.height = h;
    format.fmt.pix.pixelformat = V4L2_PIX_FMT_Z16;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    std::ostringstream wanted;
    wanted << "Z16 " << w << "x" << h;
    if (internal::Ioctl(fd_, VIDIOC_S_FMT, &format) != 0)
      fail("VIDIOC_S_FMT " + wanted.str() + ": " + Errno());
    const v4l2_pix_format& pix = format.fmt.pix;
    if (pix.pixelformat != V4L2_PIX_FMT_Z16 || pix.width != w || pix.height != h) {
      std::ostringstream got;
      got << "asked for " << wanted.str() << ", the driver set " << FourccText(pix.pixelformat) << " "
          << pix.width << "x" << pix.height << "; its Z16 modes: " << ModesText(node.z16_modes);
      fail(got.str());
    }
    bytes_per_line_ = pix.bytesperline != 0 ? pix.bytesperline : 2 * w;
    if (bytes_per_line_ < 2 * w)
      fail("the driver reports " + std::to_string(bytes_per_line_) + " bytes per line");

    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(options_.fps);
    if (internal::Ioctl(fd_, VIDIOC_S_PARM, &parm) != 0) fail("VIDIOC_S_PARM: " + Errno());
    if ((parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) == 0)
      fail("the driver cannot set a frame rate");
    const v4l2_fract& period = parm.parm.capture.timeperframe;
    const double fps =
        period.numerator > 0 ? static_cast<double>(period.denominator) / period.numerator : 0.0;
    if (std::fabs(fps - options_.fps) > kFpsTolerance * options_.fps) {
      std::ostringstream got;
      got << "asked for " << options_.fps << " fps at " << w << "x" << h << ", the driver set " << fps
          << " fps; its Z16 modes: " << ModesText(node.z16_modes);
      fail(got.str());
    }

    v4l2_requestbuffers request{};
    request.count = static_cast<std::uint32_t>(options_.buffers);
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    if (internal::Ioctl(fd_, VIDIOC_REQBUFS, &request) != 0) fail("VIDIOC_REQBUFS (mmap): " + Errno());
    if (request.count < 2) fail("the driver granted " + std::to_string(request.count) + " buffer(s), need 2");
    for (std::uint32_t i = 0; i < request.count && i < static_cast<std::uint32_t>(options_.buffers); ++i) {
      v4l2_buffer buffer{};
      buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buffer.memory = V4L2_MEMORY_MMAP;
      buffer.index = i;
      if (internal::Ioctl(fd_, VIDIOC_QUERYBUF, &buffer) != 0) fail("VIDIOC_QUERYBUF: " + Errno());
      void* start = mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
      if (start == MAP_FAILED) fail("mmap of buffer " + std::to_string(i) + ": " + Errno());
      buffers_.push_back(Buffer{start, buffer.length});
      if (internal::Ioctl(fd_, VIDIOC_QBUF, &buffer) != 0) fail("VIDIOC_QBUF: " + Errno());
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (internal::Ioctl(fd_, VIDIOC_STREAMON, &type) != 0) fail("VIDIOC_STREAMON: " + Errno());
  } catch (...) {
    Close();
    throw;
  }
}

void V4l2DepthSource::Close() {
  if (fd_ < 0) return;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  internal::Ioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails after an unplug; closing releases it anyway
  for (const Buffer& b : buffers_) munmap(b.start, b.length);
  buffers_.clear();
  close(fd_);
  fd_ = -1;
}

void V4l2DepthSource::MarkDisconnected(const std::string& why) {
  Close();
  ++stats_.disconnects;
  disconnect_reason_ = why;
  next_reopen_ns_ = common::MonotonicNs() + reopen_interval_ns_;
}

bool V4l2DepthSource::TryReopen(std::int64_t now) {
  if (now < next_reopen_ns_) return false;
  next_reopen_ns_ = now + reopen_interval_ns_;
  try {
    Open();
  } catch (const CameraError& e) {
    disconnect_reason_ = e.what();
    return false;
  }
  // The driver numbers frames from 0 again; continue after the last delivered one.
  sequence_base_ = tracker_.has_last() ? tracker_.last() + 1 : 0;
  ++stats_.reconnects;
  disconnect_reason_.clear();
  return true;
}

FrameStatus V4l2DepthSource::WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) {
  const std::int64_t deadline = common::MonotonicNs() + std::max<std::int64_t>(timeout_ns, 0);
  for (;;) {
    const std::int64_t now = common::MonotonicNs();
    if (fd_ < 0 && !TryReopen(now)) {
      if (now >= deadline) return FrameStatus::kDisconnected;
      common::SleepUntilMonotonicNs(std::min(deadline, next_reopen_ns_));
      continue;
    }
    const std::int64_t wait_ms = std::max<std::int64_t>((deadline - now + 999999) / 1000000, 0);
    pollfd fds{fd_, POLLIN, 0};
    const int ready = poll(&fds, 1, static_cast<int>(std::min<std::int64_t>(wait_ms, 1 << 30)));
    if (ready < 0 && errno != EINTR) {
      MarkDisconnected("poll: " + Errno());
      return FrameStatus::kDisconnected;
    }
    if (ready > 0) {
      if (fds.revents & (POLLERR | POLLHUP | POLLNVAL)) {
        MarkDisconnected("the device reported an error (unplugged?)");
        return FrameStatus::kDisconnected;
      }
      const FrameStatus status = DrainBuffers(frame);
      if (status != FrameStatus::kTimeout) return status;
    }
    if (common::MonotonicNs() >= deadline) return FrameStatus::kTimeout;
  }
}

FrameStatus V4l2DepthSource::DrainBuffers(DepthFrame* frame) {
  const std::size_t width = static_cast<std::size_t>(options_.width);
  const std::size_t height = static_cast<std::size_t>(options_.height);
  const std::size_t needed = (height - 1) * bytes_per_line_ + 2 * width;
  const auto requeue = [&](v4l2_buffer* buffer) {
    if (internal::Ioctl(fd_, VIDIOC_QBUF, buffer) == 0) return true;
    MarkDisconnected("VIDIOC_QBUF: " + Errno());
    return false;
  };
  v4l2_buffer newest{};
  bool have = false;
  for (;;) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (internal::Ioctl(fd_, VIDIOC_DQBUF, &buffer) != 0) {
      if (errno == EAGAIN) break;
      MarkDisconnected("VIDIOC_DQBUF: " + Errno());  // ENODEV or EIO after an unplug
      return FrameStatus::kDisconnected;
    }
    if ((buffer.flags & V4L2_BUF_FLAG_ERROR) || buffer.bytesused < needed ||
        buffer.index >= buffers_.size()) {
      ++stats_.invalid;
      if (!requeue(&buffer)) return FrameStatus::kDisconnected;
      continue;
    }
    if (have && !requeue(&newest)) return FrameStatus::kDisconnected;
    newest = buffer;
    have = true;
  }
  if (!have) return FrameStatus::kTimeout;
  const bool delivered = tracker_.Accept(sequence_base_ + newest.sequence, &stats_);
  if (delivered) {
    const std::int64_t now = common::MonotonicNs();
    driver_timestamps_ = (newest.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    frame->intrinsics = intrinsics_;
    frame->depth_unit_m = options_.depth_unit_m;
    frame->capture_time_ns = driver_timestamps_
                                 ? static_cast<std::int64_t>(newest.timestamp.tv_sec) * 1000000000LL +
                                       static_cast<std::int64_t>(newest.timestamp.tv_usec) * 1000LL
                                 : now;
    frame->receive_time_ns = now;
    frame->sequence = tracker_.last();
    frame->data.resize(width * height);
    const auto* source = static_cast<const std::uint8_t*>(buffers_[newest.index].start);
    for (std::size_t row = 0; row < height; ++row)
      std::memcpy(frame->data.data() + row * width, source + row * bytes_per_line_, 2 * width);
  }
  const bool requeued = requeue(&newest);  // a failure is an unplug the next call reports
  if (delivered) return FrameStatus::kFrame;
  return requeued ? FrameStatus::kTimeout : FrameStatus::kDisconnected;
}

std::string V4l2DepthSource::Describe() const {
  std::ostringstream text;
  text << "v4l2 " << path_ << " '" << card_ << "' " << options_.width << "x" << options_.height << " Z16 @"
       << options_.fps << " fps";
  if (!driver_timestamps_) text << ", receive-time stamps (the driver's are not CLOCK_MONOTONIC)";
  if (fd_ < 0) text << ", disconnected: " << disconnect_reason_;
  return text.str();
}

}  // namespace burrow::drivers::camera

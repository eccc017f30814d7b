#include "drivers/camera/v4l2_discovery.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <utility>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "common/numbered_nodes.h"
#include "drivers/camera/internal/v4l2_ioctl.h"

namespace burrow::drivers::camera {
namespace {

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string Trimmed(std::string text) {
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

std::string FormatList(const std::vector<std::uint32_t>& formats) {
  std::string list;
  for (const std::uint32_t f : formats) list += (list.empty() ? "" : ", ") + Trimmed(FourccText(f));
  return list;
}

// Why `c` is not a depth node, or "" if it is one.
std::string Rejection(const V4l2Candidate& c, const std::string& card_filter) {
  if (!c.error.empty()) return c.error;
  const bool capture = (c.caps & V4L2_CAP_VIDEO_CAPTURE) != 0;
  if (!capture && (c.caps & V4L2_CAP_META_CAPTURE) != 0)
    return "metadata node (V4L2_CAP_META_CAPTURE), not video capture";
  if (!capture) return "no video capture capability (V4L2_CAP_VIDEO_CAPTURE)";
  if ((c.caps & V4L2_CAP_STREAMING) == 0) return "no streaming I/O (V4L2_CAP_STREAMING)";
  if (std::find(c.formats.begin(), c.formats.end(), V4L2_PIX_FMT_Z16) == c.formats.end()) {
    return c.formats.empty() ? "no Z16 format (lists no capture format)"
                             : "no Z16 format (offers " + FormatList(c.formats) + ")";
  }
  if (!card_filter.empty() && Lower(c.card).find(Lower(card_filter)) == std::string::npos)
    return "Z16 node, but its card name does not contain '" + card_filter + "'";
  return "";
}

std::string Describe(const V4l2Candidate& c) {
  if (!c.error.empty()) return c.path;
  return c.path + " '" + c.card + "' (" + c.driver + (c.bus_info.empty() ? "" : ", " + c.bus_info) + ")";
}

// The frame rates the driver lists for one Z16 size (discrete intervals only; UVC lists discrete).
std::vector<double> FrameRates(int fd, std::uint32_t width, std::uint32_t height) {
  std::vector<double> rates;
  v4l2_frmivalenum interval{};
  interval.pixel_format = V4L2_PIX_FMT_Z16;
  interval.width = width;
  interval.height = height;
  for (interval.index = 0; internal::Ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &interval) == 0;
       ++interval.index) {
    if (interval.type != V4L2_FRMIVAL_TYPE_DISCRETE) break;
    const v4l2_fract& t = interval.discrete;
    if (t.numerator > 0) rates.push_back(static_cast<double>(t.denominator) / t.numerator);
  }
  return rates;
}

std::vector<V4l2Mode> Z16Modes(int fd) {
  std::vector<V4l2Mode> modes;
  v4l2_frmsizeenum size{};
  size.pixel_format = V4L2_PIX_FMT_Z16;
  for (size.index = 0; internal::Ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &size) == 0; ++size.index) {
    if (size.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
    V4l2Mode mode;
    mode.width = static_cast<int>(size.discrete.width);
    mode.height = static_cast<int>(size.discrete.height);
    mode.fps = FrameRates(fd, size.discrete.width, size.discrete.height);
    modes.push_back(std::move(mode));
  }
  return modes;
}

}  // namespace

V4l2Selection SelectDepthNode(const std::vector<V4l2Candidate>& candidates, const std::string& card_filter) {
  V4l2Selection selection;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::string rejection = Rejection(candidates[i], card_filter);
    if (!rejection.empty()) {
      selection.reasons.push_back(rejection);
    } else if (selection.chosen < 0) {
      selection.chosen = static_cast<int>(i);
      selection.reasons.push_back("Z16 depth node: selected");
    } else {
      selection.reasons.push_back("Z16 depth node, not used: " + candidates[selection.chosen].path +
                                  " comes first");
    }
  }
  return selection;
}

std::string NoDepthNodeMessage(const std::string& device, const std::string& directory,
                               const std::string& card_filter, const std::vector<V4l2Candidate>& candidates,
                               const V4l2Selection& selection) {
  std::ostringstream message;
  message << "v4l2: no D435 depth node (device: " << device;
  if (device == "auto") message << ", looked at " << directory << "/video*";
  message << "; wanted video capture + streaming with the Z16 format";
  if (!card_filter.empty()) message << " and a card name containing '" << card_filter << "'";
  message << ")";
  if (candidates.empty()) {
    message << "; there is no " << directory
            << "/video* node at all: is the camera plugged in (lsusb shows 8086:0b07 for a D435) and the "
               "uvcvideo module loaded? See docs/camera.md, \"Troubleshooting\"";
    return message.str();
  }
  message << "; tried:";
  for (std::size_t i = 0; i < candidates.size(); ++i)
    message << "\n  " << Describe(candidates[i]) << ": " << selection.reasons[i];
  return message.str();
}

std::vector<std::string> VideoNodes(const std::string& directory) {
  return common::NumberedNodes(directory, "video");
}

V4l2Candidate QueryV4l2Candidate(const std::string& path) {
  V4l2Candidate c;
  c.path = path;
  const int fd = open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    c.error = std::string("cannot open: ") + std::strerror(errno);
    return c;
  }
  v4l2_capability cap{};
  if (internal::Ioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    c.error = std::string("not a V4L2 device (VIDIOC_QUERYCAP: ") + std::strerror(errno) + ")";
    close(fd);
    return c;
  }
  c.driver = internal::FieldText(cap.driver, sizeof(cap.driver));
  c.card = internal::FieldText(cap.card, sizeof(cap.card));
  c.bus_info = internal::FieldText(cap.bus_info, sizeof(cap.bus_info));
  c.caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (c.caps & V4L2_CAP_VIDEO_CAPTURE) {
    v4l2_fmtdesc format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    for (format.index = 0; internal::Ioctl(fd, VIDIOC_ENUM_FMT, &format) == 0; ++format.index)
      c.formats.push_back(format.pixelformat);
    if (std::find(c.formats.begin(), c.formats.end(), V4L2_PIX_FMT_Z16) != c.formats.end())
      c.z16_modes = Z16Modes(fd);
  }
  close(fd);
  return c;
}

std::vector<V4l2Candidate> QueryV4l2Candidates(const std::string& directory) {
  std::vector<V4l2Candidate> candidates;
  for (const std::string& path : VideoNodes(directory)) candidates.push_back(QueryV4l2Candidate(path));
  return candidates;
}

std::string FourccText(std::uint32_t fourcc) {
  std::string text(4, '?');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    if (std::isprint(static_cast<unsigned char>(c))) text[i] = c;
  }
  return text;
}

std::string ModeText(const V4l2Mode& mode) {
  std::ostringstream text;
  text << mode.width << "x" << mode.height;
  for (std::size_t i = 0; i < mode.fps.size(); ++i) text << (i == 0 ? "@" : "/") << mode.fps[i];
  return text.str();
}

}  // namespace burrow::drivers::camera

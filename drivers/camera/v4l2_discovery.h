#pragma once
// Finding the D435's depth node among /dev/video* by what each node can do, never by its number.
//
// A D435 on a kernel >= 4.16 shows up as about six nodes (depth, IR and RGB video, each with a
// metadata node), numbered in probe order (docs/camera.md). The depth node is the one that does
// video capture with streaming I/O and lists the Z16 pixel format in VIDIOC_ENUM_FMT. Discovery is
// split in two so the decision is testable without hardware: QueryV4l2Candidates asks every node
// (the ioctl layer), SelectDepthNode is a pure function over the answers.
//
// Configure time only (opens files, allocates).

#include <cstdint>
#include <string>
#include <vector>

namespace burrow::drivers::camera {

// One Z16 frame size and the frame rates the driver lists for it.
struct V4l2Mode {
  int width = 0;
  int height = 0;
  std::vector<double> fps;  // discrete intervals, fastest first as the driver lists them
};

// What one node answered.
struct V4l2Candidate {
  std::string path;
  std::string error;       // non-empty: open or VIDIOC_QUERYCAP failed, e.g. "open: Permission denied"
  std::string driver;      // v4l2_capability.driver, e.g. "uvcvideo"
  std::string card;        // v4l2_capability.card, e.g. "Intel(R) RealSense(TM) Depth Camera 435"
  std::string bus_info;    // e.g. "usb-0000:00:14.0-1"
  std::uint32_t caps = 0;  // device_caps (capabilities on drivers without V4L2_CAP_DEVICE_CAPS)
  std::vector<std::uint32_t> formats;  // VIDIOC_ENUM_FMT fourccs of the video capture queue
  std::vector<V4l2Mode> z16_modes;     // VIDIOC_ENUM_FRAMESIZES / FRAMEINTERVALS for Z16
};

struct V4l2Selection {
  int chosen = -1;                   // index into the candidates; -1: none qualifies
  std::vector<std::string> reasons;  // per candidate: why it is (or is not) the depth node
};

// Decides which candidate is the depth node: the first (in the given order) with video capture,
// streaming, the Z16 format and, if `card_filter` is non-empty, a card name containing it
// (case-insensitive). Pure.
V4l2Selection SelectDepthNode(const std::vector<V4l2Candidate>& candidates, const std::string& card_filter);

// The error text when no candidate qualifies: names `device`, what was looked for, and every
// candidate with its reason (or that there were no nodes at all, and what to check). Pure.
std::string NoDepthNodeMessage(const std::string& device, const std::string& directory,
                               const std::string& card_filter, const std::vector<V4l2Candidate>& candidates,
                               const V4l2Selection& selection);

// The video* entries of `directory` in numeric order (video2 before video10).
std::vector<std::string> VideoNodes(const std::string& directory);
// Opens `path` and queries capabilities, capture formats and Z16 modes (errors go into .error).
V4l2Candidate QueryV4l2Candidate(const std::string& path);
// QueryV4l2Candidate over VideoNodes(directory).
std::vector<V4l2Candidate> QueryV4l2Candidates(const std::string& directory);

// "Z16 ", "YUYV": the four characters of a fourcc (non-printable bytes as '?').
std::string FourccText(std::uint32_t fourcc);
// "424x240@90/60/30" for a mode.
std::string ModeText(const V4l2Mode& mode);

}  // namespace burrow::drivers::camera

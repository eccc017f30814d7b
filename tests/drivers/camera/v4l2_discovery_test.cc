// Finding the depth node: the pure selection over synthetic candidate lists (what a D435 and other
// cameras answer), the error text, and the ioctl layer on files that are not V4L2 devices. No
// camera is needed (or present on the build machine).
#include "drivers/camera/v4l2_discovery.h"

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include "tests/drivers/camera/temp_dir.h"

namespace burrow::drivers::camera {
namespace {

using testing::ScopedTempDir;

constexpr std::uint32_t kCaptureStreaming = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
constexpr std::uint32_t kMetaStreaming = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
constexpr const char* kD435Card = "Intel(R) RealSense(TM) Depth Camera 435";

V4l2Candidate Node(const std::string& path, std::uint32_t caps, std::vector<std::uint32_t> formats,
                   const std::string& card = kD435Card) {
  V4l2Candidate c;
  c.path = path;
  c.driver = "uvcvideo";
  c.card = card;
  c.bus_info = "usb-0000:00:14.0-1";
  c.caps = caps;
  c.formats = std::move(formats);
  return c;
}

// A laptop webcam, then a D435 as uvcvideo shows it on kernel >= 4.16: depth, IR and RGB video
// nodes each followed by a metadata node (docs/camera.md).
std::vector<V4l2Candidate> WebcamAndD435() {
  return {
      Node("/dev/video0", kCaptureStreaming, {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}, "Integrated Camera"),
      Node("/dev/video1", kMetaStreaming, {}, "Integrated Camera"),
      Node("/dev/video2", kCaptureStreaming, {V4L2_PIX_FMT_Z16}),
      Node("/dev/video3", kMetaStreaming, {}),
      Node("/dev/video4", kCaptureStreaming, {V4L2_PIX_FMT_GREY, v4l2_fourcc('Y', '8', 'I', ' ')}),
      Node("/dev/video5", kMetaStreaming, {}),
      Node("/dev/video6", kCaptureStreaming, {V4L2_PIX_FMT_YUYV}),
      Node("/dev/video7", kMetaStreaming, {}),
  };
}

TEST(SelectDepthNode, PicksTheZ16CaptureNodeWhateverItsNumber) {
  const std::vector<V4l2Candidate> nodes = WebcamAndD435();
  const V4l2Selection s = SelectDepthNode(nodes, "");
  ASSERT_EQ(s.chosen, 2);
  ASSERT_EQ(s.reasons.size(), nodes.size());
  EXPECT_EQ(s.reasons[2], "Z16 depth node: selected");
  EXPECT_EQ(s.reasons[0], "no Z16 format (offers YUYV, MJPG)");
  EXPECT_EQ(s.reasons[1], "metadata node (V4L2_CAP_META_CAPTURE), not video capture");
  EXPECT_EQ(s.reasons[4], "no Z16 format (offers GREY, Y8I)");
  EXPECT_EQ(s.reasons[6], "no Z16 format (offers YUYV)");
}

TEST(SelectDepthNode, NoZ16NodeMeansNoneIsChosen) {
  std::vector<V4l2Candidate> nodes = WebcamAndD435();
  nodes.erase(nodes.begin() + 2);
  const V4l2Selection s = SelectDepthNode(nodes, "");
  EXPECT_EQ(s.chosen, -1);
  for (const std::string& reason : s.reasons) EXPECT_EQ(reason.find("selected"), std::string::npos) << reason;
}

TEST(SelectDepthNode, RequiresVideoCaptureAndStreaming) {
  const std::vector<V4l2Candidate> nodes = {
      Node("/dev/video0", V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE, {V4L2_PIX_FMT_Z16}),
      Node("/dev/video1", V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING, {V4L2_PIX_FMT_Z16}),
  };
  const V4l2Selection s = SelectDepthNode(nodes, "");
  EXPECT_EQ(s.chosen, -1);
  EXPECT_EQ(s.reasons[0], "no streaming I/O (V4L2_CAP_STREAMING)");
  EXPECT_EQ(s.reasons[1], "no video capture capability (V4L2_CAP_VIDEO_CAPTURE)");
}

TEST(SelectDepthNode, CardFilterIsACaseInsensitiveSubstring) {
  const std::vector<V4l2Candidate> nodes = {
      Node("/dev/video0", kCaptureStreaming, {V4L2_PIX_FMT_Z16}, "ToF Camera"),
      Node("/dev/video1", kCaptureStreaming, {V4L2_PIX_FMT_Z16}),
  };
  const V4l2Selection any = SelectDepthNode(nodes, "");
  EXPECT_EQ(any.chosen, 0);
  EXPECT_EQ(any.reasons[1], "Z16 depth node, not used: /dev/video0 comes first");
  const V4l2Selection realsense = SelectDepthNode(nodes, "realsense");
  EXPECT_EQ(realsense.chosen, 1);
  EXPECT_EQ(realsense.reasons[0], "Z16 node, but its card name does not contain 'realsense'");
}

TEST(SelectDepthNode, AnUnopenableNodeKeepsItsError) {
  V4l2Candidate busy;
  busy.path = "/dev/video0";
  busy.error = "cannot open: Permission denied";
  const V4l2Selection s = SelectDepthNode({busy}, "");
  EXPECT_EQ(s.chosen, -1);
  EXPECT_EQ(s.reasons[0], "cannot open: Permission denied");
}

TEST(NoDepthNodeMessage, NamesTheDeviceWhatWasWantedAndEveryCandidate) {
  std::vector<V4l2Candidate> nodes = WebcamAndD435();
  nodes.erase(nodes.begin() + 2);
  V4l2Candidate denied;
  denied.path = "/dev/video9";
  denied.error = "cannot open: Permission denied";
  nodes.push_back(denied);
  const std::string message =
      NoDepthNodeMessage("auto", "/dev", "RealSense", nodes, SelectDepthNode(nodes, "RealSense"));
  EXPECT_NE(message.find("device: auto"), std::string::npos) << message;
  EXPECT_NE(message.find("/dev/video*"), std::string::npos) << message;
  EXPECT_NE(message.find("Z16"), std::string::npos) << message;
  EXPECT_NE(message.find("card name containing 'RealSense'"), std::string::npos) << message;
  EXPECT_NE(message.find("/dev/video0 'Integrated Camera' (uvcvideo, usb-0000:00:14.0-1): no Z16 format "
                         "(offers YUYV, MJPG)"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("/dev/video1 'Integrated Camera' (uvcvideo, usb-0000:00:14.0-1): metadata node"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("/dev/video9: cannot open: Permission denied"), std::string::npos) << message;
  // One line per candidate after the summary.
  EXPECT_EQ(static_cast<std::size_t>(std::count(message.begin(), message.end(), '\n')), nodes.size());
}

TEST(NoDepthNodeMessage, WithoutAnyNodeSaysSoAndWhatToCheck) {
  const std::string message = NoDepthNodeMessage("auto", "/dev", "", {}, SelectDepthNode({}, ""));
  EXPECT_NE(message.find("there is no /dev/video* node at all"), std::string::npos) << message;
  EXPECT_NE(message.find("uvcvideo"), std::string::npos) << message;
  EXPECT_NE(message.find("docs/camera.md"), std::string::npos) << message;
}

TEST(NoDepthNodeMessage, ExplicitDeviceIsNamed) {
  V4l2Candidate missing;
  missing.path = "/dev/video4";
  missing.error = "cannot open: No such file or directory";
  const std::string message =
      NoDepthNodeMessage("/dev/video4", "/dev", "", {missing}, SelectDepthNode({missing}, ""));
  EXPECT_NE(message.find("device: /dev/video4"), std::string::npos) << message;
  EXPECT_EQ(message.find("looked at"), std::string::npos) << message;  // no scan for an explicit path
  EXPECT_NE(message.find("/dev/video4: cannot open: No such file or directory"), std::string::npos)
      << message;
}

TEST(VideoNodes, ListsVideoNodesInNumericOrderOnly) {
  ScopedTempDir dir;
  for (const char* name : {"video10", "video2", "video0", "videoX", "vide", "media0", "v4l-subdev0"})
    std::ofstream(dir / name) << "";
  EXPECT_EQ(VideoNodes(dir.path()),
            (std::vector<std::string>{dir / "video0", dir / "video2", dir / "video10"}));
  EXPECT_TRUE(VideoNodes(dir / "missing").empty());
}

TEST(QueryV4l2Candidate, AFileThatIsNotAV4l2DeviceIsRejectedWithTheIoctlError) {
  ScopedTempDir dir;
  std::ofstream(dir / "video0") << "not a device";
  const V4l2Candidate c = QueryV4l2Candidate(dir / "video0");
  EXPECT_EQ(c.path, dir / "video0");
  EXPECT_EQ(c.error, "not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)");
  // /dev/null is a character device but not a V4L2 one either.
  EXPECT_EQ(QueryV4l2Candidate("/dev/null").error,
            "not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)");
}

TEST(QueryV4l2Candidate, AMissingNodeIsAnOpenError) {
  ScopedTempDir dir;
  ASSERT_EQ(symlink((dir / "gone").c_str(), (dir / "video3").c_str()), 0);
  const std::vector<V4l2Candidate> candidates = QueryV4l2Candidates(dir.path());
  ASSERT_EQ(candidates.size(), 1u);
  EXPECT_EQ(candidates[0].error, "cannot open: No such file or directory");
}

TEST(Fourcc, TextOfKnownFormats) {
  EXPECT_EQ(FourccText(V4L2_PIX_FMT_Z16), "Z16 ");
  EXPECT_EQ(FourccText(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(FourccText(0x00313233u), "321?");
  V4l2Mode mode;
  mode.width = 424;
  mode.height = 240;
  mode.fps = {90, 60, 30};
  EXPECT_EQ(ModeText(mode), "424x240@90/60/30");
}

}  // namespace
}  // namespace burrow::drivers::camera

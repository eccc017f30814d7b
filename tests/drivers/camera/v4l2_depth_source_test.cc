// V4l2DepthSource without a camera: the default intrinsics of a mode, option checks, and the error a
// missing device gives. Streaming (S_FMT, mmap, DQBUF, unplug/replug) needs a D435 and is untested
// here (docs/camera.md, "What is untested without hardware").
#include "drivers/camera/v4l2_depth_source.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/drivers/camera/temp_dir.h"
#include "tests/support/thrown_message.h"

namespace burrow::drivers::camera {
namespace {

using ::burrow::test_support::ThrownMessage;
using testing::ScopedTempDir;

constexpr double kPi = 3.14159265358979323846;

std::string ErrorOf(const V4l2Options& options) {
  return ThrownMessage<CameraError>([&] { V4l2DepthSource source(options); });
}

TEST(D435DefaultIntrinsics, SixteenByNineModesSeeTheFull87DegreesWithSquarePixels) {
  for (const auto& [w, h] :
       {std::pair{424, 240}, {480, 270}, {640, 360}, {848, 480}, {1280, 720}, {256, 144}}) {
    const CameraIntrinsics k = D435DefaultIntrinsics(w, h);
    EXPECT_EQ(k.width, w);
    EXPECT_EQ(k.height, h);
    EXPECT_NEAR(2.0 * std::atan(w / (2.0 * k.fx)) * 180.0 / kPi, 87.0, 1e-9) << w << "x" << h;
    EXPECT_EQ(k.fy, k.fx);
    EXPECT_EQ(k.cx, w / 2.0);
    EXPECT_EQ(k.cy, h / 2.0);
  }
  // 424x240: fx = 212 / tan(43.5 deg) = 223.4014 px (vertical field 2 atan(120 / fx) = 56.5 deg).
  EXPECT_NEAR(D435DefaultIntrinsics(424, 240).fx, 223.4014, 1e-4);
}

TEST(D435DefaultIntrinsics, FourByThreeModesMustBeConfigured) {
  // 640x480 has no derivable default.
  const std::string message = ThrownMessage<CameraError>([] { D435DefaultIntrinsics(640, 480); });
  EXPECT_NE(message.find("640x480 is not a 16:9"), std::string::npos) << message;
  EXPECT_NE(message.find("narrower"), std::string::npos) << message;
  EXPECT_NE(message.find("intrinsics"), std::string::npos) << message;
}

TEST(V4l2DepthSource, MissingDeviceErrorListsEveryNodeTriedAndWhy) {
  ScopedTempDir dev;
  std::ofstream(dev / "video0") << "";
  ASSERT_EQ(symlink((dev / "unplugged").c_str(), (dev / "video1").c_str()), 0);
  V4l2Options options;
  options.directory = dev.path();
  const std::string message = ErrorOf(options);
  EXPECT_NE(message.find("v4l2: no D435 depth node (device: auto, looked at " + dev.path() + "/video*"),
            std::string::npos)
      << message;
  EXPECT_NE(
      message.find(dev / "video0" + ": not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)"),
      std::string::npos)
      << message;
  EXPECT_NE(message.find(dev / "video1" + ": cannot open: No such file or directory"), std::string::npos)
      << message;
}

TEST(V4l2DepthSource, EmptyDirectoryErrorSaysNoNodeExists) {
  ScopedTempDir dev;
  V4l2Options options;
  options.directory = dev.path();
  const std::string message = ErrorOf(options);
  EXPECT_NE(message.find("there is no " + dev.path() + "/video* node at all"), std::string::npos) << message;
}

TEST(V4l2DepthSource, ExplicitDeviceErrorNamesIt) {
  V4l2Options options;
  options.device = "/dev/null";
  const std::string message = ErrorOf(options);
  EXPECT_NE(message.find("device: /dev/null"), std::string::npos) << message;
  EXPECT_NE(message.find("/dev/null: not a V4L2 device"), std::string::npos) << message;
}

TEST(V4l2DepthSource, InvalidOptionsAreRefusedBeforeAnyDeviceIsOpened) {
  V4l2Options options;
  options.directory = "/nonexistent";
  options.buffers = 1;
  EXPECT_NE(ErrorOf(options).find("buffers 1 is outside 2..32"), std::string::npos);
  options = V4l2Options{};
  options.intrinsics = CameraIntrinsics{848, 480, 424, 424, 424, 240};
  EXPECT_NE(ErrorOf(options).find("intrinsics are for 848x480, the mode is 424x240"), std::string::npos);
  options = V4l2Options{};
  options.width = 640;
  options.height = 480;  // 4:3 without intrinsics
  EXPECT_NE(ErrorOf(options).find("640x480 is not a 16:9"), std::string::npos);
  options = V4l2Options{};
  options.depth_unit_m = -0.001;
  EXPECT_NE(ErrorOf(options).find("depth unit"), std::string::npos);
}

}  // namespace
}  // namespace burrow::drivers::camera

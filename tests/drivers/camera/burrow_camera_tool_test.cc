// burrow-camera as a process: --help, `list` on a machine without a camera (this one), and
// `record --source dds` from the real burrow-sim followed by `info`.
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "drivers/camera/depth_recording.h"
#include "tests/drivers/camera/temp_dir.h"
#include "tests/drivers/dds/peer_process.h"

namespace burrow::drivers::camera {
namespace {

using dds::testing::PeerProcess;
using dds::testing::UniqueDomain;
using testing::ScopedTempDir;

const std::string kTool = BURROW_BINARY_DIR "/bin/burrow-camera";
const std::string kSim = BURROW_BINARY_DIR "/bin/burrow-sim";

// Runs the tool to completion; returns its exit code, *output gets stdout and stderr.
int RunTool(const std::vector<std::string>& args, std::string* output) {
  PeerProcess tool(kTool, args, {}, /*with_stderr=*/true);
  return tool.Wait(output);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(BurrowCameraTool, HelpNamesTheSubcommands) {
  std::string output;
  EXPECT_EQ(RunTool({"--help"}, &output), 0);
  for (const char* sub : {"list", "record", "info"}) EXPECT_TRUE(Contains(output, sub)) << output;
}

TEST(BurrowCameraTool, ListWithoutVideoNodesSaysSoAndFails) {
  ScopedTempDir dev;
  std::string output;
  EXPECT_EQ(RunTool({"list", "--directory", dev.path()}, &output), 1);
  EXPECT_TRUE(Contains(output, "there is no " + dev.path() + "/video* node at all")) << output;
}

TEST(BurrowCameraTool, ListGivesEveryNodeAndWhyItIsNotADepthNode) {
  ScopedTempDir dev;
  std::ofstream(dev / "video0") << "";
  std::string output;
  EXPECT_EQ(RunTool({"list", "--directory", dev.path()}, &output), 1);
  EXPECT_TRUE(
      Contains(output, dev / "video0\n  not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)"))
      << output;
}

TEST(BurrowCameraTool, RecordWithoutACameraNamesWhatWasTried) {
  ScopedTempDir out;
  std::string output;
  EXPECT_EQ(RunTool({"record", "--source", "v4l2", "--device", "/dev/null", "--out", out / "rec",
                     "--duration", "1"},
                    &output),
            1);
  EXPECT_TRUE(Contains(output, "burrow-camera: v4l2: no D435 depth node (device: /dev/null")) << output;
}

TEST(BurrowCameraTool, RecordsBurrowSimOverDdsAndSummarisesTheRecording) {
  if (access(kSim.c_str(), X_OK) != 0) GTEST_SKIP() << "burrow-sim is not built (BURROW_BUILD_SIM=OFF)";
  ScopedTempDir out;
  const std::string domain = std::to_string(UniqueDomain(31));
  PeerProcess sim(kSim, {"--scenario", BURROW_SOURCE_DIR "/config/scenarios/pipe.yaml", "--mode", "realtime",
                         "--domain", domain, "--duration", "30"});
  std::string output;
  ASSERT_EQ(
      RunTool({"record", "--source", "dds", "--domain", domain, "--out", out / "rec", "--duration", "3"},
              &output),
      0)
      << output;
  EXPECT_TRUE(Contains(output, "source: dds burrow/sim/depth (domain " + domain)) << output;
  EXPECT_TRUE(Contains(output, "recorded " + out / "rec" + ": ")) << output;

  const Recording recording = LoadRecording(out / "rec");
  EXPECT_GE(recording.entries.size(), 5u);  // 10 Hz for the part of 3 s after burrow-sim started
  EXPECT_EQ(recording.intrinsics.width, 424);
  EXPECT_EQ(recording.intrinsics.height, 240);
  const cv::Mat first = cv::imread(out / "rec/" + recording.entries[0].file, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(first.type(), CV_16UC1);

  std::string info;
  ASSERT_EQ(RunTool({"info", out / "rec"}, &info), 0) << info;
  EXPECT_TRUE(Contains(info, "frames:     " + std::to_string(recording.entries.size()) + "\n")) << info;
  EXPECT_TRUE(Contains(info, "424x240")) << info;
  EXPECT_TRUE(Contains(info, "(fov 87.0 x 58.0 deg)")) << info;  // the simulated D435's field of view
}

TEST(BurrowCameraTool, InfoOfAMalformedRecordingNamesFileAndLine) {
  ScopedTempDir rec;
  std::ofstream(rec / "camera.yaml")
      << "format: 1\nwidth: 4\nheight: 3\nfx: 2\nfy: 2\ncx: 2\ncy: 1.5\ndepth_unit_m: 0.001\n";
  std::ofstream(rec / "index.csv") << kRecordingIndexHeader << "\n1,0,0\n";
  std::string output;
  EXPECT_EQ(RunTool({"info", rec.path()}, &output), 1);
  EXPECT_TRUE(Contains(output, rec / "index.csv" + ":2: expected 4 comma-separated fields, got 3")) << output;
}

}  // namespace
}  // namespace burrow::drivers::camera

// Recording and replay on real files: the round trip is exact, replay paces by the recorded receive
// times or runs flat out, a malformed recording is an error naming file and line, and a recorder
// whose writer is stuck drops (and counts) frames instead of blocking the depth thread.
#include "drivers/camera/depth_recording.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

#include "common/monotonic_clock.h"
#include "common/yaml_reader.h"
#include "tests/drivers/camera/temp_dir.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::drivers::camera {
namespace {

using ::burrow::test_support::ThrownMessage;
using testing::ScopedTempDir;

// A 16:9 camera with irrational focal lengths, so camera.yaml must keep every digit.
const CameraIntrinsics kCamera{
    32, 18, 16.0 / std::tan(0.7592182246175333), 16.0 / std::tan(0.7592182246175333), 16.0, 9.0};

// A frame whose pixels cover the whole 16-bit range (0 = no depth and 65535 included).
DepthFrame Frame(std::uint64_t sequence, std::int64_t capture_ns, std::int64_t receive_ns) {
  DepthFrame f;
  f.intrinsics = kCamera;
  f.depth_unit_m = 0.001;
  f.sequence = sequence;
  f.capture_time_ns = capture_ns;
  f.receive_time_ns = receive_ns;
  f.data.resize(static_cast<std::size_t>(kCamera.width) * kCamera.height);
  for (std::size_t i = 0; i < f.data.size(); ++i)
    f.data[i] = static_cast<std::uint16_t>((i * 2654435761u + sequence * 40503u) & 0xffffu);
  f.data[0] = 0;
  f.data[1] = 65535;
  return f;
}

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string ReadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

TEST(DepthRecording, RecordThenReplayGivesIdenticalFramesAndTimestamps) {
  ScopedTempDir dir;
  const std::vector<DepthFrame> frames = {Frame(1, 1000, 5000000017), Frame(2, 34333334, 5033001234),
                                          Frame(4, 100999999, 5100000000), Frame(5, -3, 5100000000),
                                          Frame(9, 9223372036854775807, 5200000001)};
  {
    DepthRecorder recorder(dir / "rec", kCamera, 0.001, "test source 'x' \"quoted\"");
    for (const DepthFrame& f : frames) ASSERT_TRUE(recorder.Record(f));
  }  // flushes
  const Recording loaded = LoadRecording(dir / "rec");
  EXPECT_EQ(loaded.source, "test source 'x' \"quoted\"");
  EXPECT_EQ(loaded.intrinsics, kCamera);  // bit-exact through camera.yaml
  EXPECT_EQ(loaded.depth_unit_m, 0.001);
  ASSERT_EQ(loaded.entries.size(), frames.size());
  EXPECT_EQ(loaded.entries[0].file, "depth_000000.png");
  EXPECT_EQ(loaded.entries[4].file, "depth_000004.png");

  ReplayDepthSource replay(dir / "rec", ReplaySpeed::kMaximum);
  EXPECT_EQ(replay.intrinsics(), kCamera);
  DepthFrame out;
  ReserveFrame(kCamera, &out);
  for (const DepthFrame& expected : frames) {
    const std::int64_t before = common::MonotonicNs();
    ASSERT_EQ(replay.WaitFrame(0, &out), FrameStatus::kFrame);
    EXPECT_EQ(out.sequence, expected.sequence);
    EXPECT_EQ(out.capture_time_ns, expected.capture_time_ns);
    EXPECT_EQ(replay.recorded_receive_time_ns(), expected.receive_time_ns);
    EXPECT_GE(out.receive_time_ns, before);  // the replay's own hand-over time
    EXPECT_EQ(out.intrinsics, kCamera);
    EXPECT_EQ(out.depth_unit_m, 0.001);
    EXPECT_EQ(out.data, expected.data);
  }
  EXPECT_EQ(replay.WaitFrame(0, &out), FrameStatus::kEnded);
  EXPECT_EQ(replay.stats().frames, frames.size());
  EXPECT_EQ(replay.stats().gaps, 2u);    // 2 -> 4, 5 -> 9
  EXPECT_EQ(replay.stats().missed, 4u);  // 3, 6, 7, 8
  EXPECT_EQ(replay.stats().invalid, 0u);
}

TEST(DepthRecording, PngsAreSixteenBitSingleChannelWithTheRawCounts) {
  ScopedTempDir dir;
  const DepthFrame frame = Frame(1, 0, 0);
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
    ASSERT_TRUE(recorder.Record(frame));
  }
  const cv::Mat png = cv::imread(dir / "depth_000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  ASSERT_EQ(png.cols, kCamera.width);
  ASSERT_EQ(png.rows, kCamera.height);
  EXPECT_EQ(png.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(png.at<std::uint16_t>(0, 1), 65535);
  EXPECT_EQ(png.at<std::uint16_t>(17, 31), frame.data[17 * 32 + 31]);
  EXPECT_EQ(ReadFile(dir / "index.csv"),
            "sequence,capture_time_ns,receive_time_ns,file\n1,0,0,depth_000000.png\n");
}

TEST(DepthRecording, DestructionWritesEveryQueuedFrame) {
  ScopedTempDir dir;
  std::uint64_t accepted = 0;
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "", RecorderOptions{8});
    for (std::uint64_t s = 1; s <= 8; ++s) accepted += recorder.Record(Frame(s, 0, 0)) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 8u);  // eight free slots
  EXPECT_EQ(LoadRecording(dir.path()).entries.size(), 8u);
}

TEST(DepthRecording, FinishWritesTheQueueAndLaterFramesAreDropped) {
  ScopedTempDir dir;
  DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
  for (std::uint64_t s = 1; s <= 3; ++s) ASSERT_TRUE(recorder.Record(Frame(s, 0, 0)));
  recorder.Finish();
  EXPECT_EQ(recorder.written(), 3u);
  EXPECT_FALSE(recorder.Record(Frame(4, 0, 0)));
  EXPECT_EQ(recorder.dropped(), 1u);
  recorder.Finish();  // idempotent
  EXPECT_EQ(LoadRecording(dir.path()).entries.size(), 3u);
}

TEST(DepthRecording, ReplayAtRecordedSpeedNeverHandsAFrameOverEarly) {
  ScopedTempDir dir;
  const std::int64_t offsets[] = {0, 20000000, 45000000};  // ns after the first frame's receive time
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(recorder.Record(Frame(i + 1, i, 7000000000 + offsets[i])));
  }
  ReplayDepthSource replay(dir.path(), ReplaySpeed::kRecorded);
  DepthFrame out;
  const std::int64_t start = common::MonotonicNs();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(replay.WaitFrame(1000000000, &out), FrameStatus::kFrame);
    EXPECT_GE(out.receive_time_ns, start + offsets[i]) << i;
    EXPECT_EQ(replay.recorded_receive_time_ns(), 7000000000 + offsets[i]);
  }
  EXPECT_EQ(replay.WaitFrame(0, &out), FrameStatus::kEnded);
}

TEST(DepthRecording, MaximumSpeedIgnoresTheRecordedSpacing) {
  ScopedTempDir dir;
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(recorder.Record(Frame(i + 1, 0, i * 10000000000LL)));  // 10 s apart
  }
  DepthFrame out;
  ReplayDepthSource fast(dir.path(), ReplaySpeed::kMaximum);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(fast.WaitFrame(0, &out), FrameStatus::kFrame) << i;
  EXPECT_EQ(fast.WaitFrame(0, &out), FrameStatus::kEnded);
  // At recorded speed, polling right after the first frame finds the next one 10 s away.
  ReplayDepthSource paced(dir.path(), ReplaySpeed::kRecorded);
  EXPECT_EQ(paced.WaitFrame(0, &out), FrameStatus::kFrame);
  EXPECT_EQ(paced.WaitFrame(0, &out), FrameStatus::kTimeout);
}

TEST(DepthRecording, FullSlotsDropAndCountInsteadOfBlocking) {
  ScopedTempDir dir;
  // The first frame's PNG path is a FIFO: the writer thread blocks opening it until this test
  // reads it, so the only slot stays busy for as long as the test wants, without sleeps.
  ASSERT_EQ(mkfifo((dir / "depth_000000.png").c_str(), 0600), 0);
  const DepthFrame first = Frame(1, 10, 20);
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "", RecorderOptions{1});
    ASSERT_TRUE(recorder.Record(first));
    EXPECT_FALSE(recorder.Record(Frame(2, 11, 21)));
    EXPECT_FALSE(recorder.Record(Frame(3, 12, 22)));
    EXPECT_EQ(recorder.dropped(), 2u);
    EXPECT_EQ(recorder.written(), 0u);
    // Unblock the writer: read the PNG it streams into the FIFO.
    const std::string png = ReadFile(dir / "depth_000000.png");
    const cv::Mat decoded =
        cv::imdecode(std::vector<std::uint8_t>(png.begin(), png.end()), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(decoded.type(), CV_16UC1);
    EXPECT_EQ(std::vector<std::uint16_t>(decoded.begin<std::uint16_t>(), decoded.end<std::uint16_t>()),
              first.data);
  }
  EXPECT_EQ(ReadFile(dir / "index.csv"),
            "sequence,capture_time_ns,receive_time_ns,file\n1,10,20,depth_000000.png\n");
}

TEST(DepthRecording, RecordNeverAllocatesWhetherItQueuesDropsOrRefuses) {
  ASSERT_TRUE(tools::AllocationCounter::Works());
  ScopedTempDir dir;
  ASSERT_EQ(mkfifo((dir / "depth_000000.png").c_str(), 0600), 0);  // holds the writer, as above
  const std::vector<DepthFrame> frames = {Frame(1, 0, 0), Frame(2, 0, 0), Frame(3, 0, 0), Frame(4, 0, 0)};
  DepthFrame other = Frame(5, 0, 0);
  other.intrinsics.cx = 0.0;
  DepthRecorder recorder(dir.path(), kCamera, 0.001, "", RecorderOptions{2});
  long allocations = 0;
  {
    tools::AllocationCounter counter;
    for (const DepthFrame& f : frames) recorder.Record(f);
    recorder.Record(other);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(recorder.dropped(), 2u);  // frame 1 being written, frame 2 queued, 3 and 4 dropped
  EXPECT_EQ(recorder.mismatched(), 1u);
  ReadFile(dir / "depth_000000.png");  // lets the writer finish before the recorder goes
}

TEST(DepthRecording, FramesOfAnotherCameraAreRefusedAndCounted) {
  ScopedTempDir dir;
  DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
  DepthFrame other = Frame(1, 0, 0);
  other.intrinsics.fx += 1e-9;
  EXPECT_FALSE(recorder.Record(other));
  DepthFrame unit = Frame(2, 0, 0);
  unit.depth_unit_m = 0.0001;
  EXPECT_FALSE(recorder.Record(unit));
  DepthFrame short_data = Frame(3, 0, 0);
  short_data.data.pop_back();
  EXPECT_FALSE(recorder.Record(short_data));
  EXPECT_EQ(recorder.mismatched(), 3u);
  EXPECT_EQ(recorder.dropped(), 0u);
}

TEST(DepthRecording, RefusesADirectoryThatHoldsARecording) {
  ScopedTempDir dir;
  { DepthRecorder first(dir.path(), kCamera, 0.001, ""); }
  const std::string message =
      ThrownMessage<CameraError>([&] { DepthRecorder second(dir.path(), kCamera, 0.001, ""); });
  EXPECT_NE(message.find("already holds a recording"), std::string::npos) << message;
}

TEST(DepthRecording, UndecodablePngIsSkippedAndCounted) {
  ScopedTempDir dir;
  {
    DepthRecorder recorder(dir.path(), kCamera, 0.001, "");
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(recorder.Record(Frame(i + 1, 0, 0)));
  }
  // An 8-bit image where frame 2's 16-bit depth should be.
  cv::imwrite(dir / "depth_000001.png", cv::Mat(kCamera.height, kCamera.width, CV_8UC1, cv::Scalar(7)));
  ReplayDepthSource replay(dir.path(), ReplaySpeed::kMaximum);
  DepthFrame out;
  ASSERT_EQ(replay.WaitFrame(0, &out), FrameStatus::kFrame);
  EXPECT_EQ(out.sequence, 1u);
  ASSERT_EQ(replay.WaitFrame(0, &out), FrameStatus::kFrame);
  EXPECT_EQ(out.sequence, 3u);
  EXPECT_EQ(replay.stats().invalid, 1u);
}

// A recording directory written by hand: camera.yaml and an index with `lines` after the header.
class MalformedRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFile(dir_ / "camera.yaml",
              "format: 1\nsource: hand\nwidth: 32\nheight: 18\nfx: 16\nfy: 16\ncx: 16\ncy: 9\ndepth_unit_m: "
              "0.001\n");
    for (const char* name : {"a.png", "b.png"}) WriteFile(dir_ / name, "");
  }
  // The CameraError message LoadRecording throws for this index text.
  std::string IndexError(const std::string& index) {
    WriteFile(dir_ / "index.csv", index);
    SCOPED_TRACE("index.csv:\n" + index);  // names the index should it be accepted
    return ThrownMessage<CameraError>([&] { LoadRecording(dir_.path()); });
  }
  std::string Header() const { return std::string(kRecordingIndexHeader) + "\n"; }

  ScopedTempDir dir_;
};

TEST_F(MalformedRecording, ErrorsNameTheIndexFileAndLine) {
  const std::string index = dir_ / "index.csv";
  EXPECT_EQ(
      IndexError("seq,capture,receive,file\n"),
      index + ":1: expected the header '" + kRecordingIndexHeader + "', got 'seq,capture,receive,file'");
  EXPECT_EQ(IndexError(Header() + "1,0,0,a.png\n2,0,0\n"),
            index + ":3: expected 4 comma-separated fields, got 3");
  EXPECT_EQ(IndexError(Header() + "1,0,0,a.png,\n"), index + ":2: expected 4 comma-separated fields, got 5");
  EXPECT_EQ(IndexError(Header() + "x1,0,0,a.png\n"), index + ":2: sequence 'x1' is not an unsigned integer");
  EXPECT_EQ(IndexError(Header() + "-1,0,0,a.png\n"), index + ":2: sequence '-1' is not an unsigned integer");
  EXPECT_EQ(IndexError(Header() + "1,0.5,0,a.png\n"), index + ":2: capture_time_ns '0.5' is not an integer");
  EXPECT_EQ(IndexError(Header() + "1,0,99999999999999999999,a.png\n"),
            index + ":2: receive_time_ns '99999999999999999999' is not an integer");
  EXPECT_EQ(IndexError(Header() + "1,0,0,a.png\n1,0,0,b.png\n"),
            index + ":3: sequence 1 is not greater than the previous line's 1");
  EXPECT_EQ(IndexError(Header() + "1,0,10,a.png\n2,0,9,b.png\n"),
            index + ":3: receive_time_ns 9 is earlier than the previous line's 10");
  EXPECT_EQ(IndexError(Header() + "1,0,0,c.png\n"), index + ":2: c.png does not exist in " + dir_.path());
  EXPECT_EQ(IndexError(Header() + "1,0,0,../a.png\n"),
            index + ":2: file '../a.png' is not a .png name inside the recording");
  EXPECT_EQ(IndexError(Header() + "1,0,0,a.jpg\n"),
            index + ":2: file 'a.jpg' is not a .png name inside the recording");
  EXPECT_EQ(IndexError(Header() + "\n"), index + ":2: expected 4 comma-separated fields, got 0");
}

TEST_F(MalformedRecording, AWellFormedHandWrittenIndexLoads) {
  WriteFile(dir_ / "index.csv", Header() + "1,-5,0,a.png\n3,7,0,b.png\n");
  const Recording recording = LoadRecording(dir_.path());
  ASSERT_EQ(recording.entries.size(), 2u);
  EXPECT_EQ(recording.entries[0].capture_time_ns, -5);
  EXPECT_EQ(recording.entries[1].sequence, 3u);
  EXPECT_EQ(recording.entries[1].file, "b.png");
}

TEST_F(MalformedRecording, CameraFileErrorsNameTheFileAndKey) {
  WriteFile(dir_ / "index.csv", Header());
  WriteFile(dir_ / "camera.yaml",
            "format: 1\nwidth: 32\nheight: 18\nfx: 0\nfy: 16\ncx: 16\ncy: 9\ndepth_unit_m: 0.001\n");
  EXPECT_EQ(ThrownMessage<CameraError>([&] { LoadRecording(dir_.path()); }),
            dir_ / "camera.yaml" + ": fx = 0, fy = 16 px are not finite positive focal lengths");
  WriteFile(
      dir_ / "camera.yaml",
      "format: 1\nwidth: 32\nheight: 18\nfx: 16\nfy: 16\ncx: 16\ncy: 9\ndepth_unit_m: 0.001\nfocal: 3\n");
  const std::string unknown_key = ThrownMessage<common::ConfigError>([&] { LoadRecording(dir_.path()); });
  EXPECT_NE(unknown_key.find("camera.yaml"), std::string::npos) << unknown_key;
  EXPECT_NE(unknown_key.find("focal"), std::string::npos) << unknown_key;
  EXPECT_THROW(LoadRecording(dir_ / "nothing_here"), common::ConfigError);
}

}  // namespace
}  // namespace burrow::drivers::camera

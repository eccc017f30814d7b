#pragma once
// Depth recordings: DepthRecorder writes frames to a directory, ReplayDepthSource plays one back,
// so a session on the robot can be re-run through the depth pipeline offline.
//
// Format (docs/camera.md, "Recording format"), one directory per recording:
//   camera.yaml   format: 1, source (Describe() of the recorded source), width, height, fx, fy, cx,
//                 cy (px), depth_unit_m — the camera model of every frame (17 significant digits,
//                 so values read back bit-exact)
//   index.csv     header "sequence,capture_time_ns,receive_time_ns,file", then one line per frame
//                 in recording order; sequence strictly increasing, receive_time_ns non-decreasing
//   depth_NNNNNN.png  one 16-bit single-channel PNG per frame (lossless Z16 counts, OpenCV), NNNNNN
//                 = 0, 1, 2, ... in recording order
//
// Memory model of the recorder: `slots` frames are allocated at construction. Record() (the depth
// thread) copies a frame into a free slot and hands it to the recorder's writer thread through two
// lock-free rings (common/spsc_ring.h), so it never blocks on the disk and never allocates; with
// every slot busy the frame is dropped and counted. The writer thread encodes the PNG, then appends
// the index line (so an interrupted recording's index lists only complete files).

#include <atomic>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <semaphore.h>

#include "common/spsc_ring.h"
#include "drivers/camera/depth_frame.h"
#include "drivers/camera/depth_source.h"

namespace burrow::drivers::camera {

inline constexpr const char* kRecordingCameraFile = "camera.yaml";
inline constexpr const char* kRecordingIndexFile = "index.csv";
inline constexpr const char* kRecordingIndexHeader = "sequence,capture_time_ns,receive_time_ns,file";
inline constexpr int kRecordingFormat = 1;

struct RecordingEntry {
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  std::int64_t receive_time_ns = 0;
  std::string file;  // PNG name inside the recording directory
};

struct Recording {
  std::string directory;
  std::string source;  // what was recorded (a source's Describe())
  CameraIntrinsics intrinsics;
  double depth_unit_m = 0.0;
  std::vector<RecordingEntry> entries;
};

// Reads and checks camera.yaml and index.csv (every listed PNG must exist). Throws CameraError (or
// common::ConfigError for camera.yaml) naming the file and, for the index, the line.
Recording LoadRecording(const std::string& directory);

struct RecorderOptions {
  int slots = 8;  // frames that may wait for the writer thread, 1..kMaxRecorderSlots
};
inline constexpr int kMaxRecorderSlots = 16;

class DepthRecorder {
 public:
  // Creates `directory` (and parents), writes camera.yaml and the index header and starts the writer
  // thread. Throws CameraError if the directory already holds a recording or cannot be written, or
  // for invalid intrinsics, depth unit or options.
  DepthRecorder(const std::string& directory, const CameraIntrinsics& intrinsics, double depth_unit_m,
                const std::string& source, const RecorderOptions& options = {});
  DepthRecorder(const DepthRecorder&) = delete;
  DepthRecorder& operator=(const DepthRecorder&) = delete;
  // Finish().
  ~DepthRecorder();

  // Queues a copy of `frame` for writing. False, and counted, when every slot is busy or the
  // recorder is finished (dropped) or the frame's camera model or size is not the recording's
  // (mismatched). Depth thread only (one caller); never blocks, never allocates.
  bool Record(const DepthFrame& frame);
  // Writes every frame still queued and stops the writer thread (the counters are then final).
  // Blocks on the disk: call it from the thread that calls Record, after the last Record. Idempotent.
  void Finish();

  // Counters, any thread.
  std::uint64_t written() const { return written_.load(std::memory_order_acquire); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t mismatched() const { return mismatched_.load(std::memory_order_relaxed); }
  std::uint64_t write_errors() const { return write_errors_.load(std::memory_order_relaxed); }
  // The first write error's message ("" if none). Any thread; not real-time safe.
  std::string first_error() const;
  const std::string& directory() const { return directory_; }

 private:
  struct Slot {
    DepthFrame frame;
    std::uint64_t file_index = 0;
  };

  void RunWriter();
  void WriteSlot(const Slot& slot);

  const std::string directory_;
  const CameraIntrinsics intrinsics_;
  const double depth_unit_m_;
  std::vector<Slot> slots_;
  common::SpscRing<int, kMaxRecorderSlots> free_;    // depth thread pops, writer pushes
  common::SpscRing<int, kMaxRecorderSlots> filled_;  // depth thread pushes, writer pops
  sem_t work_;                                       // posted once per filled slot and once to stop
  std::uint64_t next_file_index_ = 0;                // depth thread only
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> mismatched_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  mutable std::mutex error_mutex_;
  std::string first_error_;
  std::ofstream index_;  // writer thread only, after construction
  std::thread writer_;   // last: starts after everything above exists
};

enum class ReplaySpeed {
  kRecorded,  // frames handed over with the recorded spacing of their receive times
  kMaximum,   // as fast as WaitFrame is called
};

// Plays a recording back. Frames carry the recorded sequence, capture time, camera model and data;
// receive_time_ns is the replay's own hand-over time (CLOCK_MONOTONIC, so the depth stage judges
// age as it does live); the recorded receive time is recorded_receive_time_ns(). Decoding uses
// OpenCV, which allocates per frame: replay is an offline source. A PNG that no longer decodes to
// the recording's size is counted invalid and skipped. After the last frame: kEnded.
class ReplayDepthSource final : public DepthSource {
 public:
  // Loads and checks the recording (LoadRecording); throws its errors.
  ReplayDepthSource(const std::string& directory, ReplaySpeed speed);

  FrameStatus WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) override;
  std::string Describe() const override;
  CameraIntrinsics intrinsics() const override { return recording_.intrinsics; }
  SourceStats stats() const override { return stats_; }

  // The recorded receive time of the last frame delivered.
  std::int64_t recorded_receive_time_ns() const { return recorded_receive_time_ns_; }
  const Recording& recording() const { return recording_; }

 private:
  Recording recording_;
  ReplaySpeed speed_;
  std::size_t next_ = 0;
  std::int64_t start_ns_ = 0;  // monotonic time of the first frame's hand-over
  std::int64_t recorded_receive_time_ns_ = 0;
  SequenceTracker tracker_;
  SourceStats stats_;
};

}  // namespace burrow::drivers::camera

#include "drivers/camera/depth_recording.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "common/monotonic_clock.h"
#include "common/yaml_reader.h"

namespace burrow::drivers::camera {
namespace {

namespace fs = std::filesystem;

// PNG zlib level: 1 is the fastest; the data is lossless at every level.
constexpr int kPngCompression = 1;

std::string FrameFileName(std::uint64_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "depth_%06llu.png", static_cast<unsigned long long>(index));
  return name;
}

std::string CameraYaml(const CameraIntrinsics& k, double depth_unit_m, const std::string& source) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("burrow depth recording: the camera model of every frame (docs/camera.md)");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kRecordingFormat;
  out << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << source;
  out << YAML::Key << "width" << YAML::Value << k.width;
  out << YAML::Key << "height" << YAML::Value << k.height;
  out << YAML::Key << "fx" << YAML::Value << k.fx;
  out << YAML::Key << "fy" << YAML::Value << k.fy;
  out << YAML::Key << "cx" << YAML::Value << k.cx;
  out << YAML::Key << "cy" << YAML::Value << k.cy;
  out << YAML::Key << "depth_unit_m" << YAML::Value << depth_unit_m;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// Parses a whole decimal field; false on anything else (sign for unsigned, overflow, junk).
bool ParseInt64(const std::string& text, std::int64_t* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = value;
  return true;
}

bool ParseUint64(const std::string& text, std::uint64_t* out) {
  if (text.empty() || text[0] < '0' || text[0] > '9') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = value;
  return true;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

void LoadCamera(const std::string& path, Recording* recording) {
  const common::YamlReader yaml = common::YamlReader::FromFile(path);
  yaml.GetInRange<int>("format", kRecordingFormat, kRecordingFormat);
  recording->source = yaml.Get<std::string>("source", "");
  CameraIntrinsics& k = recording->intrinsics;
  k.width = yaml.Get<int>("width");
  k.height = yaml.Get<int>("height");
  k.fx = yaml.Get<double>("fx");
  k.fy = yaml.Get<double>("fy");
  k.cx = yaml.Get<double>("cx");
  k.cy = yaml.Get<double>("cy");
  recording->depth_unit_m = yaml.Get<double>("depth_unit_m");
  yaml.RejectUnknownKeys();
  std::string problem = IntrinsicsProblem(k);
  if (problem.empty()) problem = DepthUnitProblem(recording->depth_unit_m);
  if (!problem.empty()) throw CameraError(path + ": " + problem);
}

void LoadIndex(const std::string& path, Recording* recording) {
  std::ifstream file(path);
  if (!file) throw CameraError(path + ": cannot open: " + std::strerror(errno));
  const auto fail = [&](std::size_t line, const std::string& what) {
    throw CameraError(path + ":" + std::to_string(line) + ": " + what);
  };
  std::string line;
  if (!std::getline(file, line) || line != kRecordingIndexHeader)
    fail(1, "expected the header '" + std::string(kRecordingIndexHeader) + "', got '" + line + "'");
  for (std::size_t number = 2; std::getline(file, line); ++number) {
    const std::vector<std::string> fields = SplitCsv(line);
    if (fields.size() != 4)
      fail(number, "expected 4 comma-separated fields, got " + std::to_string(fields.size()));
    RecordingEntry entry;
    if (!ParseUint64(fields[0], &entry.sequence))
      fail(number, "sequence '" + fields[0] + "' is not an unsigned integer");
    if (!ParseInt64(fields[1], &entry.capture_time_ns))
      fail(number, "capture_time_ns '" + fields[1] + "' is not an integer");
    if (!ParseInt64(fields[2], &entry.receive_time_ns))
      fail(number, "receive_time_ns '" + fields[2] + "' is not an integer");
    entry.file = fields[3];
    if (entry.file.empty() || entry.file.find('/') != std::string::npos ||
        fs::path(entry.file).extension() != ".png")
      fail(number, "file '" + entry.file + "' is not a .png name inside the recording");
    if (!recording->entries.empty()) {
      const RecordingEntry& previous = recording->entries.back();
      if (entry.sequence <= previous.sequence)
        fail(number, "sequence " + fields[0] + " is not greater than the previous line's " +
                         std::to_string(previous.sequence));
      if (entry.receive_time_ns < previous.receive_time_ns)
        fail(number, "receive_time_ns " + fields[2] + " is earlier than the previous line's " +
                         std::to_string(previous.receive_time_ns));
    }
    std::error_code error;
    if (!fs::is_regular_file(fs::path(recording->directory) / entry.file, error))
      fail(number, entry.file + " does not exist in " + recording->directory);
    recording->entries.push_back(std::move(entry));
  }
}

}  // namespace

Recording LoadRecording(const std::string& directory) {
  Recording recording;
  recording.directory = directory;
  LoadCamera((fs::path(directory) / kRecordingCameraFile).string(), &recording);
  LoadIndex((fs::path(directory) / kRecordingIndexFile).string(), &recording);
  return recording;
}

DepthRecorder::DepthRecorder(const std::string& directory, const CameraIntrinsics& intrinsics,
                             double depth_unit_m, const std::string& source, const RecorderOptions& options)
    : directory_(directory), intrinsics_(intrinsics), depth_unit_m_(depth_unit_m) {
  std::string problem = IntrinsicsProblem(intrinsics);
  if (problem.empty()) problem = DepthUnitProblem(depth_unit_m);
  if (problem.empty() && (options.slots < 1 || options.slots > kMaxRecorderSlots))
    problem =
        "slots " + std::to_string(options.slots) + " is outside 1.." + std::to_string(kMaxRecorderSlots);
  if (!problem.empty()) throw CameraError("depth recorder: " + problem);

  const fs::path dir(directory);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw CameraError("depth recorder: cannot create " + directory + ": " + error.message());
  for (const char* name : {kRecordingCameraFile, kRecordingIndexFile}) {
    if (fs::exists(dir / name, error))
      throw CameraError("depth recorder: " + directory + " already holds a recording (" + name + ")");
  }
  std::ofstream camera(dir / kRecordingCameraFile);
  camera << CameraYaml(intrinsics, depth_unit_m, source);
  if (!camera.flush())
    throw CameraError("depth recorder: cannot write " + (dir / kRecordingCameraFile).string());
  index_.open(dir / kRecordingIndexFile);
  index_ << kRecordingIndexHeader << '\n';
  if (!index_.flush())
    throw CameraError("depth recorder: cannot write " + (dir / kRecordingIndexFile).string());

  slots_.resize(static_cast<std::size_t>(options.slots));
  for (int i = 0; i < options.slots; ++i) {
    ReserveFrame(intrinsics, &slots_[i].frame);
    free_.TryPush(i);
  }
  sem_init(&work_, 0, 0);
  writer_ = std::thread([this] { RunWriter(); });
}

DepthRecorder::~DepthRecorder() {
  Finish();
  sem_destroy(&work_);
}

void DepthRecorder::Finish() {
  if (!writer_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  sem_post(&work_);
  writer_.join();
}

bool DepthRecorder::Record(const DepthFrame& frame) {
  if (stop_.load(std::memory_order_relaxed)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (frame.intrinsics != intrinsics_ || frame.depth_unit_m != depth_unit_m_ ||
      frame.data.size() != static_cast<std::size_t>(intrinsics_.width) * intrinsics_.height) {
    mismatched_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  int index = 0;
  if (!free_.TryPop(&index)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Slot& slot = slots_[static_cast<std::size_t>(index)];
  slot.frame = frame;  // the data fits the reserved capacity, so the copy reuses it
  slot.file_index = next_file_index_++;
  filled_.TryPush(index);  // cannot fail: at most slots_.size() indices circulate
  sem_post(&work_);
  return true;
}

std::string DepthRecorder::first_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return first_error_;
}

void DepthRecorder::RunWriter() {
  // One post per filled slot plus one to stop, and the stop post comes last: so every queued frame
  // is written before the thread ends.
  for (;;) {
    while (sem_wait(&work_) != 0 && errno == EINTR) {
    }
    int index = 0;
    if (filled_.TryPop(&index)) {
      WriteSlot(slots_[static_cast<std::size_t>(index)]);
      free_.TryPush(index);
    } else if (stop_.load(std::memory_order_acquire)) {
      return;
    }
  }
}

void DepthRecorder::WriteSlot(const Slot& slot) {
  const DepthFrame& frame = slot.frame;
  const std::string name = FrameFileName(slot.file_index);
  const std::string path = (fs::path(directory_) / name).string();
  // OpenCV only reads the data; the Mat wraps it without a copy.
  const cv::Mat image(frame.intrinsics.height, frame.intrinsics.width, CV_16UC1,
                      const_cast<std::uint16_t*>(frame.data.data()));
  std::string error;
  try {
    if (!cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, kPngCompression}))
      error = "cannot write " + path;
  } catch (const cv::Exception& e) {
    error = "cannot write " + path + ": " + e.what();
  }
  if (error.empty()) {
    index_ << frame.sequence << ',' << frame.capture_time_ns << ',' << frame.receive_time_ns << ',' << name
           << '\n';
    if (!index_.flush()) error = "cannot append to " + directory_ + "/" + kRecordingIndexFile;
  }
  if (!error.empty()) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (first_error_.empty()) first_error_ = error;
    return;
  }
  written_.fetch_add(1, std::memory_order_release);
}

ReplayDepthSource::ReplayDepthSource(const std::string& directory, ReplaySpeed speed)
    : recording_(LoadRecording(directory)), speed_(speed) {}

FrameStatus ReplayDepthSource::WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) {
  const std::int64_t now = common::MonotonicNs();
  const std::int64_t deadline = now + std::max<std::int64_t>(timeout_ns, 0);
  if (next_ == 0) start_ns_ = now;
  const CameraIntrinsics& k = recording_.intrinsics;
  while (next_ < recording_.entries.size()) {
    const RecordingEntry& entry = recording_.entries[next_];
    if (speed_ == ReplaySpeed::kRecorded) {
      const std::int64_t due = start_ns_ + (entry.receive_time_ns - recording_.entries[0].receive_time_ns);
      if (due > deadline) {
        common::SleepUntilMonotonicNs(deadline);
        return FrameStatus::kTimeout;
      }
      common::SleepUntilMonotonicNs(due);
    }
    ++next_;
    const cv::Mat image =
        cv::imread((std::filesystem::path(recording_.directory) / entry.file).string(), cv::IMREAD_UNCHANGED);
    if (image.type() != CV_16UC1 || image.cols != k.width || image.rows != k.height ||
        !image.isContinuous()) {
      ++stats_.invalid;
      continue;
    }
    tracker_.Accept(entry.sequence, &stats_);  // always new: the index is strictly increasing
    const auto* pixels = image.ptr<std::uint16_t>();
    frame->intrinsics = k;
    frame->depth_unit_m = recording_.depth_unit_m;
    frame->capture_time_ns = entry.capture_time_ns;
    frame->receive_time_ns = common::MonotonicNs();
    frame->sequence = entry.sequence;
    frame->data.assign(pixels, pixels + image.total());
    recorded_receive_time_ns_ = entry.receive_time_ns;
    return FrameStatus::kFrame;
  }
  return FrameStatus::kEnded;
}

std::string ReplayDepthSource::Describe() const {
  std::ostringstream text;
  text << "replay " << recording_.directory << " (" << recording_.entries.size() << " frames "
       << recording_.intrinsics.width << "x" << recording_.intrinsics.height << ", "
       << (speed_ == ReplaySpeed::kRecorded ? "recorded speed" : "maximum speed")
       << "; recorded from: " << (recording_.source.empty() ? "?" : recording_.source) << ")";
  return text.str();
}

}  // namespace burrow::drivers::camera

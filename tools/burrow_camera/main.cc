// burrow-camera: field tool for the depth camera (docs/camera.md).
//
//   burrow-camera list [--directory /dev] [--card TEXT]
//   burrow-camera record --source v4l2|dds [--device auto] [--width 424 --height 240 --fps 30]
//                        [--domain N --interface lo] --out DIR [--duration S]
//   burrow-camera info DIR

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <linux/videodev2.h>

#include "common/monotonic_clock.h"
#include "drivers/camera/dds_depth_source.h"
#include "drivers/camera/depth_recording.h"
#include "drivers/camera/v4l2_depth_source.h"
#include "drivers/camera/v4l2_discovery.h"

namespace burrow::drivers::camera {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

std::string CapsText(std::uint32_t caps) {
  std::string text;
  const auto add = [&](std::uint32_t bit, const char* name) {
    if (caps & bit) text += (text.empty() ? "" : "|") + std::string(name);
  };
  add(V4L2_CAP_VIDEO_CAPTURE, "video-capture");
  add(V4L2_CAP_META_CAPTURE, "meta-capture");
  add(V4L2_CAP_STREAMING, "streaming");
  return text.empty() ? "none" : text;
}

int List(const std::string& directory, const std::string& card) {
  const std::vector<V4l2Candidate> candidates = QueryV4l2Candidates(directory);
  const V4l2Selection selection = SelectDepthNode(candidates, card);
  if (candidates.empty()) {
    std::printf("%s\n", NoDepthNodeMessage("auto", directory, card, candidates, selection).c_str());
    return 1;
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const V4l2Candidate& c = candidates[i];
    std::printf("%s%s\n", c.path.c_str(), static_cast<int>(i) == selection.chosen ? "  <- depth node" : "");
    if (c.error.empty()) {
      std::string formats;
      for (const std::uint32_t f : c.formats) formats += (formats.empty() ? "" : " ") + FourccText(f);
      std::printf("  card '%s', driver %s, bus %s\n  caps %s, formats %s\n", c.card.c_str(), c.driver.c_str(),
                  c.bus_info.c_str(), CapsText(c.caps).c_str(), formats.empty() ? "none" : formats.c_str());
      for (const V4l2Mode& mode : c.z16_modes) std::printf("  Z16 %s\n", ModeText(mode).c_str());
    }
    std::printf("  %s\n", selection.reasons[i].c_str());
  }
  return selection.chosen >= 0 ? 0 : 1;
}

struct RecordArgs {
  std::string source = "v4l2";
  std::string device = "auto";
  std::string card;
  int width = 424;
  int height = 240;
  int fps = 30;
  // v4l2 intrinsics, px; NaN: not given (then all four default to D435DefaultIntrinsics).
  double fx = std::nan(""), fy = std::nan(""), cx = std::nan(""), cy = std::nan("");
  double depth_unit_m = 0.001;
  std::uint32_t domain = 1;
  std::string interface_name = "lo";
  std::string topic = kTopicSimDepth;
  std::string out;
  double duration_s = 10.0;
  int slots = 8;
};

std::unique_ptr<DepthSource> MakeSource(const RecordArgs& a) {
  if (a.source == "dds") {
    DdsDepthOptions options;
    options.participant.domain_id = a.domain;
    options.participant.network_interface = a.interface_name;
    options.topic = a.topic;
    options.width = a.width;
    options.height = a.height;
    return std::make_unique<DdsDepthSource>(options);
  }
  V4l2Options options;
  options.device = a.device;
  options.card_filter = a.card;
  options.width = a.width;
  options.height = a.height;
  options.fps = a.fps;
  options.depth_unit_m = a.depth_unit_m;
  const int given = !std::isnan(a.fx) + !std::isnan(a.fy) + !std::isnan(a.cx) + !std::isnan(a.cy);
  if (given != 0 && given != 4) throw CameraError("give all of --fx --fy --cx --cy, or none");
  if (given == 4) options.intrinsics = CameraIntrinsics{a.width, a.height, a.fx, a.fy, a.cx, a.cy};
  return std::make_unique<V4l2DepthSource>(options);
}

void PrintProgress(double elapsed_s, const SourceStats& s, const DepthRecorder* recorder) {
  std::printf(
      "%6.1f s: %llu frames, %llu written, %llu dropped, %llu repeated, %llu invalid, %llu missed, "
      "%llu disconnects\n",
      elapsed_s, static_cast<unsigned long long>(s.frames),
      static_cast<unsigned long long>(recorder ? recorder->written() : 0),
      static_cast<unsigned long long>(recorder ? recorder->dropped() : 0),
      static_cast<unsigned long long>(s.repeated), static_cast<unsigned long long>(s.invalid),
      static_cast<unsigned long long>(s.missed), static_cast<unsigned long long>(s.disconnects));
  std::fflush(stdout);
}

int Record(const RecordArgs& args) {
  std::unique_ptr<DepthSource> source = MakeSource(args);
  std::printf("source: %s\nrecording to %s for %g s (Ctrl-C stops)\n", source->Describe().c_str(),
              args.out.c_str(), args.duration_s);
  DepthFrame frame;
  ReserveFrame(CameraIntrinsics{args.width, args.height, 1, 1, 0, 0}, &frame);
  std::unique_ptr<DepthRecorder> recorder;  // created with the first frame's camera model
  const std::int64_t start = common::MonotonicNs();
  const std::int64_t end = start + static_cast<std::int64_t>(args.duration_s * 1e9);
  std::int64_t next_progress = start + 1000000000LL;
  for (std::int64_t now = start; now < end && !g_stop.load(); now = common::MonotonicNs()) {
    const FrameStatus status = source->WaitFrame(std::min<std::int64_t>(end - now, 100000000LL), &frame);
    if (status == FrameStatus::kEnded) break;
    if (status == FrameStatus::kFrame) {
      if (!recorder) {
        recorder = std::make_unique<DepthRecorder>(args.out, frame.intrinsics, frame.depth_unit_m,
                                                   source->Describe(), RecorderOptions{args.slots});
      }
      recorder->Record(frame);
    }
    if (common::MonotonicNs() >= next_progress) {
      PrintProgress(static_cast<double>(common::MonotonicNs() - start) * 1e-9, source->stats(),
                    recorder.get());
      next_progress += 1000000000LL;
    }
  }
  if (recorder) recorder->Finish();  // writes what is queued
  const SourceStats stats = source->stats();
  PrintProgress(static_cast<double>(common::MonotonicNs() - start) * 1e-9, stats, recorder.get());
  if (stats.frames == 0) {
    std::fprintf(stderr, "burrow-camera: no frame from %s in %g s\n", source->Describe().c_str(),
                 args.duration_s);
    return 1;
  }
  std::printf(
      "recorded %s: %llu frames delivered, %llu written, %llu dropped (recorder busy), %llu "
      "mismatched, %llu write errors\n",
      args.out.c_str(), static_cast<unsigned long long>(stats.frames),
      static_cast<unsigned long long>(recorder->written()),
      static_cast<unsigned long long>(recorder->dropped()),
      static_cast<unsigned long long>(recorder->mismatched()),
      static_cast<unsigned long long>(recorder->write_errors()));
  if (recorder->write_errors() > 0)
    std::fprintf(stderr, "burrow-camera: %s\n", recorder->first_error().c_str());
  return recorder->write_errors() == 0 ? 0 : 1;
}

int Info(const std::string& directory) {
  const Recording rec = LoadRecording(directory);
  const CameraIntrinsics& k = rec.intrinsics;
  std::printf("recording:  %s\nsource:     %s\n", rec.directory.c_str(), rec.source.c_str());
  std::printf("camera:     %dx%d, fx %.3f fy %.3f cx %.3f cy %.3f px (fov %.1f x %.1f deg), %g m per count\n",
              k.width, k.height, k.fx, k.fy, k.cx, k.cy,
              2.0 * std::atan(k.width / (2.0 * k.fx)) * 180.0 / kPi,
              2.0 * std::atan(k.height / (2.0 * k.fy)) * 180.0 / kPi, rec.depth_unit_m);
  std::printf("frames:     %zu\n", rec.entries.size());
  if (rec.entries.empty()) return 0;
  const RecordingEntry& first = rec.entries.front();
  const RecordingEntry& last = rec.entries.back();
  const double span_s = static_cast<double>(last.receive_time_ns - first.receive_time_ns) * 1e-9;
  std::uint64_t missed = 0;
  for (std::size_t i = 1; i < rec.entries.size(); ++i)
    missed += rec.entries[i].sequence - rec.entries[i - 1].sequence - 1;
  std::printf("sequence:   %llu .. %llu (%llu skipped)\n", static_cast<unsigned long long>(first.sequence),
              static_cast<unsigned long long>(last.sequence), static_cast<unsigned long long>(missed));
  std::printf("duration:   %.3f s of receive time", span_s);
  if (span_s > 0.0) std::printf(", %.2f frames/s", static_cast<double>(rec.entries.size() - 1) / span_s);
  std::printf("\ncapture:    %.3f .. %.3f s (source clock)\n",
              static_cast<double>(first.capture_time_ns) * 1e-9,
              static_cast<double>(last.capture_time_ns) * 1e-9);
  return 0;
}

}  // namespace
}  // namespace burrow::drivers::camera

int main(int argc, char** argv) {
  namespace camera = burrow::drivers::camera;
  CLI::App app{
      "burrow-camera: find, record and inspect the depth camera. `list` shows every /dev/video* node and "
      "why it is or is not the D435's depth node (video capture + streaming + Z16); `record` writes a "
      "V4L2 or burrow-sim DDS depth stream to a recording directory (16-bit PNGs + index.csv + "
      "camera.yaml, docs/camera.md); `info` summarises a recording."};
  app.require_subcommand(1);

  std::string directory = "/dev";
  std::string card;
  CLI::App* list =
      app.add_subcommand("list", "list V4L2 nodes and which one is the depth node (exit 1: none)");
  list->add_option("--directory", directory, "where to look for video* nodes");
  list->add_option("--card", card, "only accept nodes whose card name contains this (any case)");

  camera::RecordArgs args;
  CLI::App* record = app.add_subcommand("record", "record a depth stream to a directory");
  record->add_option("--source", args.source, "v4l2 (the D435) or dds (burrow-sim's burrow/sim/depth)")
      ->check(CLI::IsMember({"v4l2", "dds"}));
  record->add_option("--device", args.device, "v4l2: auto (found by capability and Z16) or /dev/videoN");
  record->add_option("--card", args.card, "v4l2 auto: card name must contain this");
  record->add_option("--width", args.width, "px (16:9 modes keep the ~87 deg field of view)")
      ->check(CLI::Range(1, camera::kMaxFrameSide));
  record->add_option("--height", args.height, "px")->check(CLI::Range(1, camera::kMaxFrameSide));
  record->add_option("--fps", args.fps, "v4l2: frames per second")->check(CLI::Range(1, 1000));
  record->add_option("--fx", args.fx,
                     "v4l2: focal length, px (default: from the 87 deg HFOV for 16:9 modes)");
  record->add_option("--fy", args.fy, "v4l2: focal length, px");
  record->add_option("--cx", args.cx, "v4l2: principal point, px");
  record->add_option("--cy", args.cy, "v4l2: principal point, px");
  record->add_option("--depth-unit", args.depth_unit_m, "v4l2: metres per count")->check(CLI::PositiveNumber);
  record->add_option("--domain", args.domain, "dds: domain id")->check(CLI::Range(0, 232));
  record->add_option("--interface", args.interface_name, "dds: network interface");
  record->add_option("--topic", args.topic, "dds: topic");
  record->add_option("--out", args.out, "recording directory (created; must not hold a recording)")
      ->required();
  record->add_option("--duration", args.duration_s, "wall seconds to record")->check(CLI::PositiveNumber);
  record->add_option("--slots", args.slots, "frames that may wait for the disk writer")
      ->check(CLI::Range(1, camera::kMaxRecorderSlots));

  std::string info_directory;
  CLI::App* info = app.add_subcommand("info", "summarise a recording");
  info->add_option("directory", info_directory, "recording directory")->required();

  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, camera::OnSignal);
  std::signal(SIGTERM, camera::OnSignal);
  try {
    if (list->parsed()) return camera::List(directory, card);
    if (record->parsed()) return camera::Record(args);
    return camera::Info(info_directory);
  } catch (const std::exception& e) {  // CameraError, DdsError, ConfigError: the whole message
    std::fprintf(stderr, "burrow-camera: %s\n", e.what());
    return 1;
  }
}

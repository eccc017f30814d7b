#include "drivers/camera/dds_depth_source.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/monotonic_clock.h"

namespace burrow::drivers::camera {
namespace {

bool FinitePositive(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

const char* DepthImageProblem(const DepthImageMsg& msg, int expected_width, int expected_height) {
  if (msg.width < 1 || msg.width > kMaxFrameSide || msg.height < 1 || msg.height > kMaxFrameSide)
    return "width or height outside 1..4096 px";
  if (msg.data._length != static_cast<std::uint64_t>(msg.width) * msg.height)
    return "data length is not width * height";
  if (std::strncmp(msg.encoding, kDepthEncodingZ16, sizeof(msg.encoding)) != 0) return "encoding is not z16";
  if (!FinitePositive(msg.depth_unit)) return "depth_unit is not finite and positive";
  if (!FinitePositive(msg.fx) || !FinitePositive(msg.fy)) return "fx or fy is not finite and positive";
  if (!std::isfinite(msg.cx) || !std::isfinite(msg.cy)) return "cx or cy is not finite";
  if (expected_width > 0 && (msg.width != static_cast<std::uint32_t>(expected_width) ||
                             msg.height != static_cast<std::uint32_t>(expected_height)))
    return "frame size differs from the configured width x height";
  return nullptr;
}

DdsDepthSource::DdsDepthSource(const DdsDepthOptions& options)
    : options_(options),
      participant_(options.participant),
      topic_(
          participant_.CreateTopic(options.topic.c_str(), dds::MessageTraits<DepthImageMsg>::descriptor())),
      reader_(participant_.CreateReader(topic_, dds::kStreamReaderQos, nullptr)),
      waitset_(dds_create_waitset(participant_.handle())),
      condition_(dds_create_readcondition(reader_.get(), DDS_ANY_STATE)) {
  if ((options.width > 0) != (options.height > 0) || options.width < 0 || options.height < 0 ||
      options.width > kMaxFrameSide || options.height > kMaxFrameSide) {
    throw CameraError("dds depth: width and height must both be 0 (any) or both 1..4096");
  }
  // The waitset wakes on data and on writers matching or leaving (so a lost sender is reported at
  // once, not at the end of the timeout).
  if (waitset_.get() < 0 || condition_.get() < 0 ||
      dds_waitset_attach(waitset_.get(), condition_.get(), condition_.get()) != DDS_RETCODE_OK ||
      dds_set_status_mask(reader_.get(), DDS_SUBSCRIPTION_MATCHED_STATUS) != DDS_RETCODE_OK ||
      dds_waitset_attach(waitset_.get(), reader_.get(), reader_.get()) != DDS_RETCODE_OK) {
    throw dds::DdsError("dds depth: cannot create the waitset on " + options.topic);
  }
  // Cyclone deserialises into this sample's buffer and grows it only for a larger frame.
  const std::size_t pixels =
      static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height);
  if (pixels > 0) {
    scratch_.data._buffer = static_cast<std::uint16_t*>(dds_alloc(pixels * sizeof(std::uint16_t)));
    scratch_.data._maximum = static_cast<std::uint32_t>(pixels);
  }
  scratch_.data._release = true;
}

DdsDepthSource::~DdsDepthSource() {
  reader_ = dds::Entity();  // nothing takes into scratch_ any more
  dds_sample_free(&scratch_, dds::MessageTraits<DepthImageMsg>::descriptor(), DDS_FREE_CONTENTS);
}

bool DdsDepthSource::UpdateConnection() {
  const bool has_writer = matched_writers() > 0;  // reading the status also resets its trigger
  const bool lost = had_writer_ && !has_writer;
  // Regaining a writer is a reconnect only if one was lost before (counted as a disconnect).
  if (has_writer && !had_writer_ && stats_.disconnects > 0) ++stats_.reconnects;
  if (lost) ++stats_.disconnects;
  had_writer_ = has_writer;
  return lost;
}

bool DdsDepthSource::TakeNewest(DepthFrame* frame) {
  void* samples[1] = {&scratch_};
  dds_sample_info_t info{};
  while (dds_take(reader_.get(), samples, &info, 1, 1) > 0) {
    if (!info.valid_data) continue;  // a writer's dispose/unregister: no data
    const DepthImageMsg& msg = scratch_;
    const char* problem = DepthImageProblem(msg, options_.width, options_.height);
    if (problem != nullptr) {
      ++stats_.invalid;
      last_rejection_ = problem;
      continue;
    }
    if (!tracker_.Accept(msg.seq, &stats_)) continue;
    intrinsics_ = CameraIntrinsics{
        static_cast<int>(msg.width), static_cast<int>(msg.height), msg.fx, msg.fy, msg.cx, msg.cy};
    frame->intrinsics = intrinsics_;
    frame->depth_unit_m = msg.depth_unit;
    frame->capture_time_ns = static_cast<std::int64_t>(msg.stamp_ns);
    frame->receive_time_ns = common::MonotonicNs();
    frame->sequence = msg.seq;
    frame->data.assign(msg.data._buffer, msg.data._buffer + msg.data._length);
    return true;
  }
  return false;
}

FrameStatus DdsDepthSource::WaitFrame(std::int64_t timeout_ns, DepthFrame* frame) {
  const std::int64_t deadline = common::MonotonicNs() + std::max<std::int64_t>(timeout_ns, 0);
  for (;;) {
    if (TakeNewest(frame)) return FrameStatus::kFrame;
    if (UpdateConnection()) return FrameStatus::kDisconnected;  // the last writer just left
    const std::int64_t now = common::MonotonicNs();
    if (now >= deadline) break;
    dds_waitset_wait(waitset_.get(), nullptr, 0, deadline - now);
  }
  return had_writer_ ? FrameStatus::kTimeout : FrameStatus::kDisconnected;
}

std::string DdsDepthSource::Describe() const {
  std::ostringstream text;
  text << "dds " << options_.topic << " (domain " << options_.participant.domain_id << ", "
       << options_.participant.network_interface << ")";
  if (options_.width > 0) text << " expecting " << options_.width << "x" << options_.height << " z16";
  if (intrinsics_.width > 0) text << ", last frame " << intrinsics_.width << "x" << intrinsics_.height;
  text << ", " << matched_writers() << " writer(s)";
  return text.str();
}

}  // namespace burrow::drivers::camera

// Depth pipeline latency with the reference pipe student (build/policies/go2_pipe_student_reference):
// a publisher writes 424x240 Z16 frames at 30 fps over Cyclone DDS on loopback (as burrow-sim's
// camera does), the controller's DepthWorker thread takes them with DdsDepthSource, preprocesses
// them and runs the encoder at 10 Hz, and a loop-side thread polls the SeqLock as the control loop
// does. Prints, per processed frame:
//   write -> ready    frame written by the publisher -> snapshot visible to the loop
//   compute           preprocessing + encoder (DepthSnapshot::compute_ns)
// Run: build/bin/depth_pipeline_bench [seconds]   (numbers only; nothing is asserted)

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "common/domain_lease.h"
#include "common/monotonic_clock.h"
#include "common/robot_model.h"
#include "controller/depth_worker.h"
#include "drivers/camera/dds_depth_source.h"
#include "drivers/camera/depth_image_msg.h"
#include "policy/bundle.h"
#include "policy/policy_runtime.h"

namespace {

using namespace burrow;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void Line(const char* name, const std::vector<double>& us) {
  std::printf("  %-15s median %8.0f us   p90 %8.0f us   p99 %8.0f us   max %8.0f us   (%zu)\n", name,
              Quantile(us, 0.5), Quantile(us, 0.9), Quantile(us, 0.99), Quantile(us, 1.0), us.size());
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const common::RobotModel robot =
      common::RobotModel::FromConfig(BURROW_SOURCE_DIR "/config/robots/go2/robot.yaml");
  policy::PolicyRuntime runtime(
      policy::LoadPolicyBundle(BURROW_BINARY_DIR "/policies/go2_pipe_student_reference", robot), robot);
  policy::DepthStage* stage = runtime.depth_stage();

  common::DomainLease lease;
  const drivers::dds::ParticipantConfig participant_config{lease.id(), "lo"};
  drivers::camera::DdsDepthOptions options;
  options.participant = participant_config;
  drivers::camera::DdsDepthSource source(options);
  controller::DepthWorker worker(&source, stage, controller::DepthClock::kCaptureTime, 1.0);

  // The publisher: a pipe-like frame (depth growing towards the image centre), stamped with the
  // monotonic clock so the loop side can measure from the write.
  drivers::dds::Participant participant(participant_config);
  drivers::dds::Writer<drivers::camera::DepthImageMsg> writer(participant, drivers::camera::kTopicSimDepth,
                                                              drivers::dds::EndpointQos{false, 1});
  constexpr int kWidth = 424, kHeight = 240;
  std::vector<std::uint16_t> pixels(kWidth * kHeight);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const double r = std::hypot((u - kWidth / 2.0) / kWidth, (v - kHeight / 2.0) / kHeight);
      pixels[v * kWidth + u] = static_cast<std::uint16_t>(r < 0.05 ? 0 : 250.0 / r);
    }
  }
  drivers::camera::DepthImageMsg msg{};
  msg.width = kWidth;
  msg.height = kHeight;
  msg.fx = msg.fy = (kWidth / 2.0) / std::tan(87.0 * M_PI / 360.0);
  msg.cx = kWidth / 2.0;
  msg.cy = kHeight / 2.0;
  msg.depth_unit = 0.001;
  msg.min_range = 0.11;
  msg.max_range = 10.0;
  std::snprintf(msg.encoding, sizeof msg.encoding, "%s", drivers::camera::kDepthEncodingZ16);
  msg.data._buffer = pixels.data();
  msg.data._length = msg.data._maximum = static_cast<std::uint32_t>(pixels.size());

  while (writer.matched_readers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    const std::int64_t period_ns = 1000000000LL / 30;
    std::int64_t next = common::MonotonicNs();
    for (std::uint32_t seq = 1; !stop.load(); ++seq) {
      msg.seq = seq;
      msg.stamp_ns = static_cast<std::uint64_t>(common::MonotonicNs());
      writer.Write(msg);
      next += period_ns;
      common::SleepUntilMonotonicNs(next);
    }
  });
  worker.WaitFirstFrame(5.0);
  worker.Start();

  std::vector<double> write_to_ready, compute;
  std::uint64_t last = 0;
  policy::DepthSnapshot snapshot;
  const std::int64_t end = common::MonotonicNs() + static_cast<std::int64_t>(seconds * 1e9);
  while (common::MonotonicNs() < end) {
    if (worker.ReadLatest(&snapshot) != 0 && snapshot.frame_sequence != last) {
      const std::int64_t now = common::MonotonicNs();
      if (last != 0) {
        write_to_ready.push_back(static_cast<double>(now - snapshot.capture_time_ns) * 1e-3);
        compute.push_back(static_cast<double>(snapshot.compute_ns) * 1e-3);
      }
      last = snapshot.frame_sequence;
    }
    common::SleepUntilMonotonicNs(common::MonotonicNs() + 200000);  // the loop side polls every 0.2 ms
  }
  worker.Stop();
  stop.store(true);
  publisher.join();

  const controller::DepthWorkerCounters& c = worker.counters();
  std::printf("depth pipeline, reference pipe student, 424x240 @ 30 fps -> encoder at 10 Hz, %.0f s\n",
              seconds);
  Line("write -> ready", write_to_ready);
  Line("compute", compute);
  std::printf("  frames %llu, processed %llu, not due %llu, source repeats %llu, invalid %llu\n",
              static_cast<unsigned long long>(source.stats().frames),
              static_cast<unsigned long long>(c.processed.load()),
              static_cast<unsigned long long>(c.not_due.load()),
              static_cast<unsigned long long>(source.stats().repeated),
              static_cast<unsigned long long>(source.stats().invalid));
  return 0;
}

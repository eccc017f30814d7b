#include "sim_bridge/dds_bridge.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <time.h>

#include "common/monotonic_clock.h"
#include "drivers/dds/state_conversion.h"
#include "sim_bridge/internal/render_thread.h"

namespace burrow::sim {
namespace {

namespace dds = drivers::dds;

// Reliable, like Cyclone's default writer and so (notes go2_dds_interface.md §6) presumably the
// robot's: it matches best-effort and reliable readers alike.
constexpr dds::EndpointQos kRobotStreamWriterQos{true, 1};
// Depth frames are ~200 kB: best effort, so a slow reader never throttles the simulator.
constexpr dds::EndpointQos kDepthWriterQos{false, 1};
// Lockstep polls the LowCmd reader this often (the controller polls rt/lowstate the same way).
constexpr std::int64_t kPollNs = 50000;
// Lockstep: repeats of the final, unanswered LowState (every republish period) before exiting.
constexpr int kFinalRepeats = 4;
// Real time: this far behind the wall clock, the sim stops catching up and re-bases its clock.
constexpr std::int64_t kMaxLagNs = 100000000;

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A gamepad's sticks and buttons, already in the Go2 remote's conventions (drivers/input/gamepad.h).
RemoteKeyframe ToRemote(const drivers::input::GamepadState& pad) {
  RemoteKeyframe remote;
  remote.lx = pad.lx;
  remote.ly = pad.ly;
  remote.rx = pad.rx;
  remote.ry = pad.ry;
  remote.buttons = pad.buttons;
  return remote;
}

}  // namespace

std::string FormatSummaryJson(const RunSummary& s) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << "{\"sim_time_s\":" << s.sim_time_s << ",\"wall_time_s\":" << s.wall_time_s
      << ",\"startup_wait_s\":" << s.startup_wait_s << ",\"realtime_factor\":" << s.realtime_factor
      << ",\"lowstate_published\":" << s.lowstate_published << ",\"depth_frames\":" << s.depth_frames
      << ",\"depth_frames_dropped\":" << s.depth_frames_dropped
      << ",\"depth_frames_skipped\":" << s.depth_frames_skipped
      << ",\"recorded_frames\":" << s.recorded_frames << ",\"chase_frames\":" << s.chase_frames
      << ",\"viewer_frames\":" << s.viewer_frames
      << ",\"lowcmd_received\":" << s.lowcmd_received << ",\"lowcmd_rejected\":" << s.lowcmd_rejected
      << ",\"lowcmd_crc_failures\":" << s.lowcmd_crc_failures << ",\"lowcmd_invalid\":" << s.lowcmd_invalid
      << ",\"lowcmd_out_of_bounds\":" << s.lowcmd_out_of_bounds << ",\"lowcmd_applied\":" << s.lowcmd_applied
      << ",\"lowcmd_unmatched\":" << s.lowcmd_unmatched << ",\"realtime_overruns\":" << s.realtime_overruns
      << ",\"collision_periods\":" << s.collision_periods << ",\"fell\":" << (s.fell ? "true" : "false")
      << ",\"base_height_m\":" << s.base_height_m << ",\"tilt_rad\":" << s.tilt_rad
      << ",\"progress_x_m\":" << s.progress_x_m
      << ",\"failure\":" << (s.failure.empty() ? "null" : JsonString(s.failure)) << "}";
  return out.str();
}

DdsBridge::DdsBridge(SimRobot* robot, const dds::ParticipantConfig& dds_config, const BridgeOptions& options)
    : robot_(robot),
      options_(options),
      steps_per_period_(PhysicsStepsPer(robot->scenario(), options.control_hz, "--control-hz")),
      // Lockstep publishes LowState once per control period, whatever --state-hz says, so a
      // scenario whose timestep does not divide its period still runs.
      steps_per_state_(options.mode == SimMode::kRealtime
                           ? PhysicsStepsPer(robot->scenario(), options.state_hz, "--state-hz")
                           : steps_per_period_),
      remote_(robot->scenario().remote, robot->scenario().remote_operator),
      has_remote_(remote_.active() || options.remote_source != nullptr),
      participant_(dds_config),
      state_writer_(participant_, dds::kTopicLowState, kRobotStreamWriterQos),
      command_reader_(participant_, dds::kTopicLowCmd),
      truth_writer_(participant_, kTopicTruth, kRobotStreamWriterQos),
      privileged_writer_(participant_, dds::kTopicSimPrivileged, kRobotStreamWriterQos) {
  if (options.lockstep_timeout_s <= 0.0 || options.republish_period_s <= 0.0) {
    throw std::invalid_argument("lockstep timeout and republish period must be positive");
  }
  if (options.scan.x.empty() || options.scan.y.empty() || options.scan.x.size() > dds::kMaxScanAxis ||
      options.scan.y.size() > dds::kMaxScanAxis || !(options.scan.range > 0.0)) {
    throw std::invalid_argument("height-scan grid: 1 to " + std::to_string(dds::kMaxScanAxis) +
                                " points per axis and a positive range");
  }
  if (has_remote_) {
    remote_writer_ = std::make_unique<dds::Writer<dds::WirelessController>>(
        participant_, dds::kTopicWirelessController, kRobotStreamWriterQos);
  }
  if (robot->camera())
    depth_writer_ = std::make_unique<dds::Writer<DepthImageMsg>>(participant_, kTopicDepth, kDepthWriterQos);
  if (!options.record_path.empty()) {
    if (!robot->camera())
      throw std::invalid_argument("--record needs the camera (the scenario has camera.enabled: false)");
    recorder_ = std::make_unique<DepthRecorder>(options.record_path, *robot->camera());
  }
  if (!options.chase_record_path.empty()) {
    chase_recorder_ = std::make_unique<ChaseRecorder>(options.chase_record_path, *robot, options.chase_view,
                                                      options.chase_rate_hz);
  }
  if (options.viewer_rate_hz > 0.0) viewer_feed_ = std::make_unique<ViewMailbox>(robot);
  // Last, once everything they publish through exists; here, so they keep normal scheduling when
  // burrow-sim raises the pacing thread.
  if (options.mode == SimMode::kRealtime && robot->camera()) {
    depth_thread_ = std::make_unique<internal::RenderThread>(
        robot, [this](const mjData& view) { PublishFrame(robot_->RenderDepth(&view), view.time); });
  }
  if (options.mode == SimMode::kRealtime && chase_recorder_) {
    // Its OpenGL context was made current here; the render thread takes it, and gives it back.
    chase_recorder_->camera().ReleaseContext();
    chase_thread_ = std::make_unique<internal::RenderThread>(
        robot, [this](const mjData& view) { chase_recorder_->WriteDue(view); },
        [this] { chase_recorder_->camera().ReleaseContext(); });
  }
}

DdsBridge::~DdsBridge() {
  // Before any member goes: a frame still pending is written through them.
  StopRenderThreads();
}

void DdsBridge::StopRenderThreads() {
  if (depth_thread_) depth_thread_->Stop();
  if (chase_thread_) chase_thread_->Stop();
}

RunSummary DdsBridge::Run(const std::atomic<bool>& stop) {
  RunSummary summary = options_.mode == SimMode::kLockstep ? RunLockstep(stop) : RunRealtime(stop);
  Finish(&summary);
  return summary;
}

bool DdsBridge::TakeCommand(const std::uint32_t* tick, RunSummary* summary) {
  dds::Stamped<dds::LowCmd> sample;
  if (!command_reader_.ReadLatest(&sample) || sample.sequence == last_command_sequence_) return false;
  last_command_sequence_ = sample.sequence;
  if (tick != nullptr && sample.msg.reserve != *tick) {
    ++summary->lowcmd_unmatched;
    return false;
  }
  dds::ToJointCommand(sample.msg, &command_.target, &command_.mode);
  // A command beyond the scenario's bounds is counted by SimRobot and leaves the previous one in force.
  if (robot_->SetCommand(command_)) ++summary->lowcmd_applied;
  return true;
}

void DdsBridge::PublishState(RunSummary* summary) {
  robot_->ReadState(&state_);
  if (has_remote_) EncodeWirelessRemote(remote_now_, low_state_.wireless_remote);
  dds::ToLowState(state_, &low_state_);  // last: the CRC covers the remote bytes too
  RepublishState(summary);
}

void DdsBridge::RepublishState(RunSummary* summary) {
  if (state_writer_.Write(low_state_)) ++summary->lowstate_published;
}

void DdsBridge::RepublishAll(RunSummary* summary) {
  truth_writer_.Write(truth_msg_);
  PublishPrivileged(nullptr);
  if (remote_writer_) remote_writer_->Write(remote_msg_);
  if (frame_is_current_) depth_writer_->Write(depth_msg_);
  RepublishState(summary);
}

void DdsBridge::PublishPeriodic() {
  const GroundTruth truth = robot_->ReadTruth();
  if (fall_.Fallen(truth.height_above_ground, truth.tilt)) fell_ = true;
  if (truth.body_contacts > 0) ++collision_periods_;

  GroundTruthMsg& msg = truth_msg_;
  msg = GroundTruthMsg{};
  msg.time = truth.time;
  msg.tick = static_cast<std::uint32_t>(std::llround(truth.time * 1000.0));
  for (int k = 0; k < 3; ++k) {
    msg.position[k] = truth.base_position[k];
    msg.linear_velocity[k] = truth.base_linear_velocity[k];
    msg.angular_velocity[k] = truth.base_angular_velocity[k];
  }
  for (int k = 0; k < 4; ++k) msg.quaternion[k] = truth.base_quaternion[k];
  msg.progress_x = truth.progress_x;
  msg.height_above_ground = truth.height_above_ground;
  msg.tilt = truth.tilt;
  msg.body_contacts = static_cast<std::uint32_t>(truth.body_contacts);
  msg.collision_periods = static_cast<std::uint32_t>(collision_periods_);
  msg.fell = fell_;
  msg.failed = robot_->failed();
  msg.wall_contacts = static_cast<std::uint32_t>(truth.wall_contacts);
  msg.obstacle_contacts = static_cast<std::uint32_t>(truth.obstacle_contacts);
  msg.wall_impulse = truth.wall_impulse;
  msg.obstacle_impulse = truth.obstacle_impulse;
  truth_writer_.Write(msg);
  privileged_is_current_ = false;
  PublishPrivileged(&truth);
  if (options_.remote_source != nullptr) {
    // No state yet (or a torn read): the previous one stays in force; inactive: a remote that is off.
    drivers::input::GamepadState pad;
    if (options_.remote_source->Read(&pad)) remote_now_ = pad.active ? ToRemote(pad) : RemoteKeyframe{};
  } else if (remote_.active()) {
    remote_now_ = remote_.At(truth.time, YawOf(truth.base_quaternion),
                             {truth.progress_x, truth.lateral, truth.centre_line_heading});
  }
  if (remote_writer_) {
    ToWirelessController(remote_now_, &remote_msg_);
    remote_writer_->Write(remote_msg_);
  }
}

void DdsBridge::PublishPrivileged(const GroundTruth* truth) {
  // 2 x 132 rays: only while a (teacher) controller reads them. A reader that matched while
  // lockstep waits gets the current instant's sample with the next repeat.
  if (privileged_writer_.matched_readers() == 0) return;
  if (!privileged_is_current_) {
    FillPrivilegedState(*robot_, truth ? *truth : robot_->ReadTruth(), options_.scan, truth_msg_.tick,
                        &privileged_msg_);
    privileged_is_current_ = true;
  }
  privileged_writer_.Write(privileged_msg_);
}

void DdsBridge::PublishDepthIfDue() {
  frame_is_current_ = false;
  if (!depth_writer_ || !robot_->depth_due()) return;
  if (!robot_->TakeDepthFrame()) {
    ++depth_frames_dropped_;
    return;
  }
  if (depth_thread_) {
    if (!depth_thread_->Offer()) ++depth_frames_skipped_;
    return;
  }
  PublishFrame(robot_->RenderDepth(robot_->data()), robot_->data()->time);
  frame_is_current_ = true;
}

void DdsBridge::PublishFrame(const DepthCamera& camera, double time) {
  const DepthIntrinsics& k = camera.intrinsics();
  DepthImageMsg& msg = depth_msg_;
  msg = DepthImageMsg{};
  msg.stamp_ns = static_cast<std::uint64_t>(std::llround(time * 1e9));
  msg.seq = ++depth_sequence_;
  msg.width = static_cast<std::uint32_t>(k.width);
  msg.height = static_cast<std::uint32_t>(k.height);
  msg.fx = k.fx;
  msg.fy = k.fy;
  msg.cx = k.cx;
  msg.cy = k.cy;
  msg.depth_unit = 0.001;  // DepthCamera renders millimetres
  msg.min_range = camera.options().min_range;
  msg.max_range = camera.options().max_range;
  std::strncpy(msg.encoding, kDepthEncoding, sizeof(msg.encoding) - 1);
  // The frame is serialised straight from the camera's buffer; Cyclone only reads it.
  const auto& depth = camera.depth_mm();
  msg.data._buffer = const_cast<std::uint16_t*>(depth.data());
  msg.data._length = msg.data._maximum = static_cast<std::uint32_t>(depth.size());
  msg.data._release = false;
  if (depth_writer_->Write(msg)) ++depth_frames_;
  if (recorder_) {
    recorder_->Write(camera);
    ++recorded_frames_;
  }
}

void DdsBridge::OfferViewerIfDue() {
  if (!viewer_feed_) return;
  const double time = robot_->data()->time;
  // Within half a physics step, as the cameras' instants; a full mailbox is tried again next time.
  if (time + robot_->scenario().timestep / 2 < next_viewer_time_ || !viewer_feed_->Offer()) return;
  next_viewer_time_ = (std::floor(time * options_.viewer_rate_hz + 0.5) + 1.0) / options_.viewer_rate_hz;
}

void DdsBridge::RecordChaseIfDue(RunSummary* summary) {
  if (!chase_recorder_) return;
  if (!chase_thread_) {
    summary->chase_frames += static_cast<std::uint64_t>(chase_recorder_->WriteDue());
    return;
  }
  // A frame due while the previous one still renders is offered again at the next step; the
  // recorder repeats the frame it renders for every instant it was late, so the video keeps time.
  const int due = chase_recorder_->FramesDueBy(robot_->data()->time);
  if (due > chase_frames_offered_ && chase_thread_->Offer()) chase_frames_offered_ = due;
}

DdsBridge::Wait DdsBridge::AwaitAnswer(std::uint32_t tick, const std::atomic<bool>& stop, bool first,
                                       RunSummary* summary) {
  const std::int64_t start = common::MonotonicNs();
  const std::int64_t republish_ns = static_cast<std::int64_t>(options_.republish_period_s * 1e9);
  // Before the first answer the controller may still be starting: wait as long as it takes.
  const std::int64_t give_up = first ? std::numeric_limits<std::int64_t>::max()
                                     : start + static_cast<std::int64_t>(options_.lockstep_timeout_s * 1e9);
  std::int64_t next_republish = start + republish_ns;
  for (;;) {
    if (TakeCommand(&tick, summary)) return Wait::kAnswered;
    if (stop.load(std::memory_order_relaxed)) return Wait::kStopped;
    const std::int64_t now = common::MonotonicNs();
    if (now >= give_up) return Wait::kTimedOut;
    if (now >= next_republish) {
      RepublishAll(summary);
      next_republish = now + republish_ns;
    }
    common::SleepUntilMonotonicNs(now + kPollNs);
  }
}

RunSummary DdsBridge::RunLockstep(const std::atomic<bool>& stop) {
  RunSummary summary;
  const std::int64_t start = common::MonotonicNs();
  std::int64_t first_answer = 0;
  for (;;) {
    // Depth, truth, remote and privileged observation before the LowState, so they are there when
    // the controller wakes on it; the frame first: it may take longer to render than the
    // controller's joystick timeout, which the remote's age is judged by on the wall clock.
    PublishDepthIfDue();
    PublishPeriodic();
    PublishState(&summary);
    // After the LowState: the controller computes its answer while the frame renders.
    RecordChaseIfDue(&summary);
    OfferViewerIfDue();
    const double time = robot_->data()->time;
    if (robot_->failed() || (options_.duration_s > 0.0 && time >= options_.duration_s - 1e-9)) break;
    const Wait wait = AwaitAnswer(state_.tick, stop, first_answer == 0, &summary);
    if (wait == Wait::kStopped) break;
    if (wait == Wait::kTimedOut) {
      std::ostringstream message;
      message << "lockstep: no LowCmd with reserve = " << state_.tick
              << " (the tick of the last LowState) within " << options_.lockstep_timeout_s
              << " s; is the controller running with --lockstep?";
      summary.failure = message.str();
      break;
    }
    if (first_answer == 0) {
      first_answer = common::MonotonicNs();
      summary.startup_wait_s = static_cast<double>(first_answer - start) * 1e-9;
    }
    robot_->Step(steps_per_period_);
  }
  if (first_answer != 0)
    summary.wall_time_s = static_cast<double>(common::MonotonicNs() - first_answer) * 1e-9;
  if (summary.failure.empty() && !stop.load(std::memory_order_relaxed)) {
    // The last instant is never answered, so nothing would repeat it if it were lost (it can be,
    // when the process exits right after writing): repeat it a few times before leaving.
    for (int repeat = 0; repeat < kFinalRepeats; ++repeat) {
      common::SleepUntilMonotonicNs(common::MonotonicNs() +
                                    static_cast<std::int64_t>(options_.republish_period_s * 1e9));
      RepublishAll(&summary);
    }
  }
  return summary;
}

RunSummary DdsBridge::RunRealtime(const std::atomic<bool>& stop) {
  RunSummary summary;
  const std::int64_t step_ns = std::llround(robot_->scenario().timestep * 1e9);
  const std::int64_t start = common::MonotonicNs();
  std::int64_t origin = start;
  PublishPeriodic();
  PublishDepthIfDue();
  PublishState(&summary);
  RecordChaseIfDue(&summary);
  OfferViewerIfDue();
  for (std::int64_t step = 1; !stop.load(std::memory_order_relaxed); ++step) {
    if (options_.duration_s > 0.0 && robot_->data()->time >= options_.duration_s - 1e-9) break;
    TakeCommand(nullptr, &summary);
    if (robot_->Step(1) == StepStatus::kFailed) break;
    if (step % steps_per_period_ == 0) PublishPeriodic();
    PublishDepthIfDue();
    if (step % steps_per_state_ == 0) PublishState(&summary);
    RecordChaseIfDue(&summary);
    OfferViewerIfDue();
    const std::int64_t deadline = origin + step * step_ns;
    const std::int64_t now = common::MonotonicNs();
    if (now > deadline + kMaxLagNs) {
      ++summary.realtime_overruns;
      origin = now - step * step_ns;
    } else {
      common::SleepUntilMonotonicNs(deadline);
    }
  }
  summary.wall_time_s = static_cast<double>(common::MonotonicNs() - start) * 1e-9;
  StopRenderThreads();  // the last frames written: the counts are final
  if (chase_recorder_) {
    chase_recorder_->WriteDue();  // the instants after the last offer taken, up to the end
    summary.chase_frames = static_cast<std::uint64_t>(chase_recorder_->frames());
  }
  return summary;
}

void DdsBridge::Finish(RunSummary* summary) const {
  summary->sim_time_s = robot_->data()->time;
  if (summary->wall_time_s > 0.0) summary->realtime_factor = summary->sim_time_s / summary->wall_time_s;
  const dds::ReaderCounters counters = command_reader_.counters();
  summary->lowcmd_received = counters.received;
  summary->lowcmd_crc_failures = counters.crc_failures;
  summary->lowcmd_invalid = counters.invalid;
  summary->lowcmd_out_of_bounds = robot_->commands_rejected();
  summary->lowcmd_rejected = counters.crc_failures + counters.invalid + robot_->commands_rejected();
  summary->depth_frames = depth_frames_;
  summary->depth_frames_dropped = depth_frames_dropped_;
  summary->depth_frames_skipped = depth_frames_skipped_;
  summary->recorded_frames = recorded_frames_;
  summary->collision_periods = collision_periods_;
  summary->fell = fell_;
  const GroundTruth truth = robot_->ReadTruth();
  summary->base_height_m = truth.height_above_ground;
  summary->tilt_rad = truth.tilt;
  summary->progress_x_m = truth.progress_x;
  if (summary->failure.empty() && robot_->failed()) summary->failure = robot_->failure();
}

}  // namespace burrow::sim

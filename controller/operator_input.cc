#include "controller/operator_input.h"

#include <unistd.h>

#include "drivers/input/evdev_gamepad_source.h"
#include "drivers/input/go2_remote.h"
#include "drivers/input/keyboard_source.h"

namespace burrow::controller {
namespace {

namespace input = drivers::input;

Request ToRequest(input::JoystickEvent event) {
  switch (event) {
    case input::JoystickEvent::kStandUp:
      return Request::kStandUp;
    case input::JoystickEvent::kWalk:
      return Request::kWalk;
    case input::JoystickEvent::kStand:
      return Request::kStand;
    case input::JoystickEvent::kLieDown:
      return Request::kLieDown;
    case input::JoystickEvent::kEstop:
      return Request::kDamp;
    case input::JoystickEvent::kPassive:
      return Request::kPassive;
    case input::JoystickEvent::kNone:
    case input::JoystickEvent::kCount:
      break;
  }
  return Request::kNone;
}

}  // namespace

input::ShaperConfig MakeShaperConfig(const DeployConfig& config, const policy::PolicyBundle& bundle) {
  const JoystickConfig& j = config.joystick;
  input::ShaperConfig s;
  s.vx = {bundle.command_ranges.vx[0], bundle.command_ranges.vx[1]};
  s.vy = {bundle.command_ranges.vy[0], bundle.command_ranges.vy[1]};
  s.wz = {bundle.command_ranges.wz[0], bundle.command_ranges.wz[1]};
  s.period_s = 1.0 / bundle.control_hz;
  s.deadzone = j.deadzone;
  s.expo = j.expo;
  s.max_accel_vx = j.max_accel_vx;
  s.max_accel_vy = j.max_accel_vy;
  s.max_accel_wz = j.max_accel_wz;
  s.heading_hold = j.heading_hold;
  s.heading_gain = j.heading_gain;
  s.heading_max_rate = j.heading_max_rate;
  s.deadman = j.deadman;
  s.timeout_s = config.safety.joystick_timeout_s;
  return s;
}

OperatorInput::OperatorInput(const DeployConfig& config, const policy::PolicyBundle& bundle,
                             const drivers::dds::Participant& participant, ControlSocket* socket)
    : socket_timeout_s_(config.safety.joystick_timeout_s), socket_(socket) {
  const JoystickConfig& j = config.joystick;
  switch (j.source) {
    case JoystickSource::kGo2Remote:
      source_ = std::make_unique<input::Go2RemoteSource>(participant);
      break;
    case JoystickSource::kEvdev: {
      input::EvdevOptions options;
      options.device = j.device;
      options.profile = j.profile;
      options.silence_timeout_s = j.silence_timeout_s;
      source_ = std::make_unique<input::EvdevGamepadSource>(options);
      break;
    }
    case JoystickSource::kKeyboard:
      source_ = std::make_unique<input::KeyboardSource>(STDIN_FILENO);
      break;
    case JoystickSource::kNone:
      break;
  }
  if (source_) joystick_ = std::make_unique<input::Joystick>(*source_, MakeShaperConfig(config, bundle));
}

OperatorInput::~OperatorInput() = default;

void OperatorInput::Read(std::int64_t now_ns, double yaw_rad, Mode mode, CycleInputs* in) {
  if (joystick_ && mode == Mode::kWalk && last_mode_ != Mode::kWalk) joystick_->ResetCommand();
  last_mode_ = mode;

  in->velocity = {};
  in->velocity_fresh = false;
  Request joystick_request = Request::kNone;
  if (joystick_) {
    const input::JoystickOutput out = joystick_->Update(now_ns, yaw_rad);
    joystick_request = ToRequest(out.event);
    if (out.status == input::CommandStatus::kLive) {
      in->velocity = out.command;
      in->velocity_fresh = true;
    }
  }
  const Request socket_request = socket_ ? socket_->PopRequest() : Request::kNone;
  if (socket_) {
    TimedVelocity v;
    if (socket_->ReadVelocity(&v) && static_cast<double>(now_ns - v.receive_ns) * 1e-9 <= socket_timeout_s_) {
      in->velocity = v.velocity;
      in->velocity_fresh = true;
    }
  }
  if (socket_request == Request::kDamp || joystick_request == Request::kDamp) {
    in->request = Request::kDamp;
  } else {
    in->request = socket_request != Request::kNone ? socket_request : joystick_request;
  }
}

}  // namespace burrow::controller

#pragma once
// OperatorInput: where the loop's velocity command and state machine requests come from — the
// configured joystick (Go2 remote over DDS, an evdev gamepad or the terminal keyboard; see
// drivers/input/) and the control socket (burrow-ctl, scripts, the evaluation harness).
//
// Per cycle: a damp request from either side wins; otherwise a socket request comes before a
// joystick event. A fresh socket velocity overrides the joystick (a script is driving); else the
// joystick's command is used while it is live. Entering Walk resets the joystick's command shaping
// so the command ramps up from zero. Real-time safe after construction.

#include <cstdint>
#include <memory>

#include "controller/control_cycle.h"
#include "controller/control_socket.h"
#include "controller/deploy_config.h"
#include "drivers/dds/participant.h"
#include "drivers/input/gamepad.h"
#include "drivers/input/joystick.h"
#include "policy/bundle.h"

namespace burrow::controller {

class OperatorInput {
 public:
  // Opens the configured joystick source; throws std::runtime_error / DdsError naming the device.
  // `socket` may be null. Not real-time.
  OperatorInput(const DeployConfig& config, const policy::PolicyBundle& bundle,
                const drivers::dds::Participant& participant, ControlSocket* socket);
  ~OperatorInput();

  // Fills in.velocity, in.velocity_fresh and in.request for this cycle; `mode` is the mode of the
  // previous cycle. Real-time safe.
  void Read(std::int64_t now_ns, double yaw_rad, Mode mode, CycleInputs* in);

 private:
  double socket_timeout_s_;
  ControlSocket* socket_;
  std::unique_ptr<drivers::input::GamepadSource> source_;
  std::unique_ptr<drivers::input::Joystick> joystick_;
  Mode last_mode_ = Mode::kPassive;
};

// The shaper settings for a bundle's command ranges and rate. Not real-time.
drivers::input::ShaperConfig MakeShaperConfig(const DeployConfig& config, const policy::PolicyBundle& bundle);

}  // namespace burrow::controller

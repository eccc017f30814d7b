#include "drivers/input/command_shaper.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::drivers::input {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Angle in (-pi, pi].
double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// Moves `from` towards `to` by at most `step` (step <= 0: no limit).
double RateLimit(double from, double to, double step) {
  if (step <= 0.0) return to;
  return Clamp(to, from - step, from + step);
}

void Require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("CommandShaper: " + field + " " + rule);
}

void CheckRange(const CommandRange& r, const char* name) {
  Require(std::isfinite(r.min) && std::isfinite(r.max) && r.min <= 0.0 && r.max >= 0.0, std::string(name),
          "range must satisfy min <= 0 <= max (zero stick must mean zero command)");
}

}  // namespace

const char* ToString(CommandStatus status) {
  switch (status) {
    case CommandStatus::kLive:
      return "live";
    case CommandStatus::kNoInput:
      return "no_input";
    case CommandStatus::kInactive:
      return "inactive";
    case CommandStatus::kStale:
      return "stale";
    case CommandStatus::kDeadmanReleased:
      return "deadman_released";
  }
  return "?";
}

CommandShaper::CommandShaper(const ShaperConfig& config)
    : config_(config), timeout_ns_(static_cast<std::int64_t>(config.timeout_s * 1e9)) {
  CheckRange(config.vx, "vx");
  CheckRange(config.vy, "vy");
  CheckRange(config.wz, "wz");
  Require(config.period_s > 0.0 && config.period_s < 1.0, "period_s", "must be in (0, 1) s");
  Require(config.deadzone >= 0.0 && config.deadzone <= 0.9, "deadzone", "must be in [0, 0.9]");
  Require(config.expo >= 0.0 && config.expo <= 1.0, "expo", "must be in [0, 1]");
  Require(config.max_accel_vx >= 0.0 && config.max_accel_vy >= 0.0 && config.max_accel_wz >= 0.0,
          "max_accel_*", "must be >= 0");
  Require(config.heading_gain >= 0.0 && config.heading_max_rate >= 0.0, "heading_gain/heading_max_rate",
          "must be >= 0");
  Require(config.timeout_s > 0.0, "timeout_s", "must be > 0");
}

void CommandShaper::Reset() {
  last_ = common::VelocityCommand{};
  heading_latched_ = false;
}

double CommandShaper::StickToCommand(float stick, const CommandRange& range) const {
  const double s = Clamp(stick, -1.0, 1.0);
  const double magnitude = std::fabs(s);
  if (magnitude <= config_.deadzone) return 0.0;
  double u = (magnitude - config_.deadzone) / (1.0 - config_.deadzone);
  u = (1.0 - config_.expo) * u + config_.expo * u * u * u;
  return s > 0.0 ? u * range.max : u * range.min;
}

double CommandToStick(double command, const CommandRange& range, double deadzone, double expo) {
  const double full = command > 0.0 ? range.max : range.min;
  if (command == 0.0 || full == 0.0) return 0.0;
  const double f = Clamp(command / full, 0.0, 1.0);  // wanted (1 - e) u + e u^3, monotonic in u
  double u = f;
  if (expo > 0.0) {
    double lo = 0.0, hi = 1.0;  // bisection to float precision: no derivative trouble at expo 1
    for (int i = 0; i < 60; ++i) {
      u = 0.5 * (lo + hi);
      ((1.0 - expo) * u + expo * u * u * u < f ? lo : hi) = u;
    }
  }
  const double magnitude = deadzone + u * (1.0 - deadzone);
  return command > 0.0 ? magnitude : -magnitude;
}

CommandStatus CommandShaper::Shape(const GamepadState& pad, std::int64_t now_ns, double yaw_rad,
                                   common::VelocityCommand* out) {
  CommandStatus status = CommandStatus::kLive;
  if (pad.sequence == 0) {
    status = CommandStatus::kNoInput;
  } else if (!pad.active) {
    status = CommandStatus::kInactive;
  } else if (now_ns - pad.receive_ns > timeout_ns_) {
    status = CommandStatus::kStale;
  } else if (config_.deadman && !(pad.buttons & kDeadmanButton)) {
    status = CommandStatus::kDeadmanReleased;
  }
  if (status != CommandStatus::kLive) {
    Reset();
    *out = common::VelocityCommand{};
    return status;
  }

  common::VelocityCommand target;
  target.vx = StickToCommand(pad.ly, config_.vx);
  target.vy = StickToCommand(-pad.lx, config_.vy);
  target.wz = StickToCommand(-pad.rx, config_.wz);
  if (config_.heading_hold) {
    if (target.wz != 0.0 || !std::isfinite(yaw_rad)) {  // no hold without a usable yaw
      heading_latched_ = false;
    } else {
      if (!heading_latched_) {
        heading_ref_ = yaw_rad;
        heading_latched_ = true;
      }
      const double limit = config_.heading_max_rate;
      target.wz = Clamp(config_.heading_gain * WrapAngle(heading_ref_ - yaw_rad), -limit, limit);
      target.wz = Clamp(target.wz, config_.wz.min, config_.wz.max);
    }
  }

  last_.vx = RateLimit(last_.vx, target.vx, config_.max_accel_vx * config_.period_s);
  last_.vy = RateLimit(last_.vy, target.vy, config_.max_accel_vy * config_.period_s);
  last_.wz = RateLimit(last_.wz, target.wz, config_.max_accel_wz * config_.period_s);
  *out = last_;
  return status;
}

}  // namespace burrow::drivers::input

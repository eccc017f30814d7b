#pragma once
// Privileged observation terms: what only a simulator knows (the seed's teacher sees height scans,
// the base's true velocity and the episode's friction, mass and motor strength). A bundle with
// such terms is simulation-only: the controller feeds them from burrow-sim's burrow/sim/privileged
// topic, and a real robot has none (docs/policy-bundles.md, "Privileged terms").

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/robot_state.h"

namespace burrow::policy {

// Append-only; kCount is the sentinel.
enum class PrivilegedQuantity {
  kScanDown,       // surface below each scan point minus base height, m ([x][y], scan_points)
  kScanUp,         // surface above each scan point minus base height, m (scan_points)
  kBaseLinVel,     // base linear velocity, base frame, m/s (3)
  kFriction,       // sliding friction of the ground and of the pipe wall (2)
  kAddedMass,      // kg added to the base (1)
  kMotorStrength,  // torque factor per motor, policy joint order (12)
  kCount
};

inline constexpr std::pair<const char*, PrivilegedQuantity> kPrivilegedQuantities[] = {
    {"scan_down", PrivilegedQuantity::kScanDown},      {"scan_up", PrivilegedQuantity::kScanUp},
    {"base_lin_vel", PrivilegedQuantity::kBaseLinVel}, {"friction", PrivilegedQuantity::kFriction},
    {"added_mass", PrivilegedQuantity::kAddedMass},    {"motor_strength", PrivilegedQuantity::kMotorStrength},
};

// Points per axis and in all of the height-scan grid (burrow/sim/privileged's arrays).
inline constexpr int kMaxScanAxis = 16;
inline constexpr int kMaxScanPoints = kMaxScanAxis * kMaxScanAxis;

// The bundle's `privileged:` block: the height-scan grid the policy was trained with, in the
// heading frame (x forward, y left of the base), which the simulator's grid must equal.
struct PrivilegedSpec {
  std::vector<double> scan_x;  // m
  std::vector<double> scan_y;  // m
  double scan_range = 1.0;     // m, heights clipped to +-scan_range

  int scan_points() const { return static_cast<int>(scan_x.size() * scan_y.size()); }
};

// The latest privileged observation; the loop copies it into PolicyRuntime::privileged_input()
// before Step, like the depth snapshot.
struct PrivilegedInput {
  std::uint32_t tick = 0;  // ms, of the LowState of the same instant; 0 with valid == false
  bool valid = false;      // false until the first sample: Step then reads zeros
  std::array<float, kMaxScanPoints> scan_down{};
  std::array<float, kMaxScanPoints> scan_up{};
  std::array<float, 3> base_lin_vel{};
  std::array<float, 2> friction{};
  float added_mass = 0.0f;
  std::array<float, common::kNumJoints> motor_strength{};  // SDK order, as the simulator sends it
};

}  // namespace burrow::policy

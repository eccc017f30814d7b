#pragma once
// BatchEnv: N independent burrow-sim worlds in one process, stepped together, for training (the
// batch interface of issue 6; docs/sim.md "Batch environment" has the arrays, units and reward
// definitions).
//
// Each world is a SimRobot — the very object the DDS process (burrow-sim) drives — so the batch
// and the DDS sim cannot drift apart: same model generation, same motor law at physics rate, same
// state, same depth camera. One control step of a world is what one lockstep period of burrow-sim
// is: the PD targets a LowCmd carries (float32 on the wire: q_des, kp, kd; dq_des = tau_ff = 0, as
// PolicyRuntime sends them) are applied, then SimRobot::Step() advances control period / timestep
// physics steps. The outputs are what the controller would then see (the LowState's float32
// values, through the same conversion), plus what only the simulator knows: privileged
// observations, per-term rewards, done flags, progress, and the depth frame when one is due at the
// camera rate (DepthCamera, rendered exactly as burrow-sim publishes it).
//
// Episodes: Reset(world, seed) draws the episode from the seed (DomainRandomisation). A new pipe
// radius or number of obstacles needs a recompiled model, so the world is rebuilt then (~6-13 ms,
// docs/sim.md); everything else changes on the compiled model (SimRobot::Reset(EpisodeVariation)):
// the seed's obstacle layout, friction, added mass, motor strength, spawn yaw, camera pose and
// noise (~0.4 ms). Worlds are not reset inside Step(): the caller resets the done ones by index,
// and the others are untouched.
//
// Threads: a fixed pool (the calling thread plus threads - 1 workers, created at construction)
// steps the worlds, each world on one thread at a time; results do not depend on the thread count.
//
// Memory model: every array is allocated at construction, contiguous, world-major ([N, ...]), and
// never moves, so callers (the pybind11 module) may keep views on them. Step() allocates nothing,
// does no I/O, and only the pool's hand-off takes a lock. Reset() may allocate (a rebuilt world).
// Step() and Reset() are called from one thread at a time.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_bridge/internal/worker_pool.h"
#include "sim_bridge/privileged_observation.h"
#include "sim_bridge/scenario.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::sim {

// [lo, hi], drawn uniformly.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

// What Reset() draws per episode, from the episode's seed. Unset optionals keep the scenario's
// value. Drawn in a fixed order from one stream, every value always, so changing one range never
// changes the draws of the others.
struct DomainRandomisation {
  std::optional<Range> radius;                       // m, pipe inner radius (rebuilds the world)
  std::optional<std::array<int, 2>> obstacle_count;  // [lo, hi], pipe obstacles (rebuilds)
  std::optional<Range> ground_friction;              // flat floor or entry platform
  std::optional<Range> wall_friction;                // pipe staves, duct and obstacles
  Range added_base_mass{0.0, 0.0};                   // kg
  Range motor_strength{1.0, 1.0};                    // factor, drawn per motor
  Range spawn_yaw{0.0, 0.0};                         // rad
  double camera_position_jitter = 0.0;               // m, uniform +- per axis in the base frame
  Range camera_pitch{0.0, 0.0};                      // rad offset; positive looks further down
  std::optional<Range> camera_noise_per_m2;          // depth noise stddev = k * Z²
};

// What a caller fixes for one episode instead of drawing it (a curriculum level); unset: drawn
// from the episode's seed (DomainRandomisation) or the scenario's value.
struct EpisodeOverrides {
  std::optional<double> radius;           // m, pipe inner radius (rebuilds the world)
  std::optional<int> obstacle_count;      // pipe obstacles, 0-4 (rebuilds)
  std::optional<double> entrance_height;  // m, pipe inner bottom above the platform (rebuilds)
  std::optional<double> wall_friction;    // sliding coefficient of the staves, duct and obstacles
  // s before the first step in which the robot holds BatchOptions::settle_pose under settle_kp /
  // settle_kd, as burrow-controller's Stand does before Walk: the episode (its step 0, timeout,
  // start progress) begins from that stance. 0: from the spawn, under the caller's first command.
  // With BatchOptions::stand_up enabled the robot stands up first (not counted in settle_s).
  double settle_s = 0.0;
};

struct BatchOptions {
  int num_worlds = 16;
  int threads = 1;                 // 1 or 2 (the pool's size, the caller included)
  double control_hz = 50.0;        // policy rate; a whole number of the scenario's physics steps
  double episode_length_s = 20.0;  // timeout
  bool privileged = true;          // compute the height scans and contact forces
  bool depth = false;              // render depth frames at the scenario's camera rate
  ScanGrid scan;  // height-scan points (privileged_observation.h)
  // Fell: the base lower than this above the ground beneath it, or tilted further, after having
  // been up (burrow-sim's FallDetector and thresholds, sim_robot.h).
  double fall_height = kFallHeight;  // m
  double fall_tilt = kFallTilt;      // rad
  // Yaw-rate command from the heading (Extreme Parkour's heading command, policy conventions notes
  // §3.2): wz = clip(gain * wrap(heading - yaw), -limit, limit); reward exp(-(wz - gyro_z)² / sigma).
  // The heading input is relative to the centre line's tangent at the base (GroundTruth), so 0 is
  // along the pipe, through a bend too; in a straight pipe and the flat world it is the world yaw.
  double yaw_rate_gain = 0.8;
  double yaw_rate_limit = 1.0;   // rad/s
  double yaw_rate_sigma = 0.25;  // (rad/s)²
  std::uint64_t seed = 0;        // episode k of world i has seed + i + num_worlds * k by default
  DomainRandomisation randomisation;
  // The stance of EpisodeOverrides::settle_s: a pose of the robot description under the deploy
  // configs' posture gains (config/deploy/*.yaml posture.kp / kd).
  std::string settle_pose = "stand";
  double settle_kp = 60.0;  // N*m/rad
  double settle_kd = 5.0;   // N*m*s/rad
  // How a settled episode gets to that stance. Disabled: held from the spawn. Enabled: as
  // burrow-eval's trials get there through burrow-controller (control_cycle.cc, the deploy config's
  // posture and safety keys): limp (Passive) for passive_s, StandUp folds the legs into tuck_pose
  // over tuck_s with the gains ramped up and rises into settle_pose over stand_up_s, then Stand
  // blends to it over stand_s before the settle_s hold; each control cycle's targets move at most
  // max_target_step from the last and stay inside the joint limits by joint_limit_margin. The
  // stance differs (hips splayed by the fold, ~0.03 rad), and a policy trained from the held one
  // fell at r 0.5 m where it passes through the controller.
  struct StandUp {
    bool enabled = false;
    std::string tuck_pose = "tuck";
    double passive_s = 0.5;
    double tuck_s = 1.0;
    double stand_up_s = 2.0;
    double stand_s = 0.5;
    double max_target_step = 0.05;     // rad per control cycle
    double joint_limit_margin = 0.05;  // rad
  } stand_up;
};

// Reward terms, raw (unweighted), index into the rewards array.
enum class RewardTerm : int {
  kLinearVelocity = 0,     // min(v_xy . heading, vx) / (vx + 1e-5)
  kYawRate = 1,            // exp(-(wz_cmd - wz)² / sigma)
  kTorque = 2,             // sum tau², N²m²
  kTorqueChange = 3,       // sum (tau - tau_prev)², N²m²
  kJointAcceleration = 4,  // sum ((dq - dq_prev) / T)², rad²/s⁴
  kCollision = 5,          // robot bodies other than the feet pressing on the world (> 0.1 N)
  kCentreLine = 6,         // |lateral| of the base from the centre line (flat: the spawn line), m
  kCount = 7,
};
const char* RewardTermName(RewardTerm term);

// Why a world's episode ended (sticky until its Reset()).
enum class DoneReason : std::uint8_t {
  kNone = 0,
  kFell = 1,
  kTimeout = 2,
  kPassedExit = 3,  // base beyond the pipe's exit plane
  kSimFailure = 4,  // MuJoCo instability (SimRobot::failure())
};
const char* DoneReasonName(DoneReason reason);

enum class ElementType { kFloat32, kUint8, kUint16, kInt32 };

// One of the env's arrays: world-major, C-contiguous, shape [num_worlds] + shape.
struct ArrayView {
  const char* name;
  const char* doc;
  ElementType type;
  bool writable;           // an input: the caller writes it before Step()
  std::vector<int> shape;  // per world
  void* data;
};

// Why Step() refused to run (nothing was advanced).
struct StepError {
  enum class Kind { kNone, kTarget, kGain, kCommand } kind = Kind::kNone;
  int world = -1;
  int joint = -1;  // -1 for target_speed / heading
  explicit operator bool() const { return kind != Kind::kNone; }
};

class BatchEnv {
 public:
  // Builds num_worlds worlds from `scenario` and resets each (world i with seed + i). Throws
  // std::invalid_argument for bad options, common::ConfigError for a scenario (or randomised pipe)
  // the robot does not fit. Load time only: each world compiles its model (~4 ms).
  BatchEnv(const Scenario& scenario, const BatchOptions& options);
  ~BatchEnv();
  BatchEnv(const BatchEnv&) = delete;
  BatchEnv& operator=(const BatchEnv&) = delete;

  // New episode for `world` only, drawn from `seed` (DomainRandomisation) except what `overrides`
  // fixes. Outputs of the world are those of the spawn state, rewards 0, a depth frame rendered if
  // depth is on. May allocate (rebuild). Throws std::invalid_argument for an override out of range,
  // common::ConfigError for a pipe the robot does not fit (the world is then kept as it was).
  void Reset(int world, std::uint64_t seed, const EpisodeOverrides& overrides = {});
  // The same with the world's next default seed (options.seed + world + num_worlds * episode).
  void Reset(int world);

  // One control step of every world with PD targets q_des [num_worlds, 12] (SDK order, rad) and the
  // kp, kd, target_speed and heading arrays. Checks every input first: a non-finite target, a gain
  // outside the scenario's bounds or a non-finite speed or heading returns the first offender and
  // advances nothing. Allocation-free.
  StepError Step(const float* q_des);

  // Every array, in a fixed order (ArrayCatalogue() names them).
  const std::vector<ArrayView>& arrays() const { return arrays_; }
  // The array named `name`, or nullptr.
  const ArrayView* FindArray(const std::string& name) const;
  // Names and docs of the arrays, in the order of arrays(), without an instance.
  static const std::vector<std::pair<const char*, const char*>>& ArrayCatalogue();

  int num_worlds() const { return options_.num_worlds; }
  int physics_steps_per_control() const { return physics_steps_; }
  double control_period() const { return control_period_; }
  const BatchOptions& options() const { return options_; }
  const Scenario& scenario() const { return scenario_; }
  // World `index`'s robot (replaced when Reset() rebuilds the world).
  const SimRobot& world(int index) const;
  // Times the world was rebuilt (recompiled) by Reset() since construction.
  std::uint64_t rebuilds() const { return rebuilds_; }

 private:
  struct World;
  static void StepTask(void* env, int world);
  void StepWorld(int index);
  // Holds options_.settle_pose under the settle gains for `seconds` (EpisodeOverrides::settle_s),
  // after options_.stand_up's sequence when it is enabled.
  void Settle(World& w, double seconds);
  // options_.stand_up's sequence from the spawn, then hold_s in Stand; `posture`: the settle command.
  void StandUp(World& w, MotorCommand posture, double hold_s);
  // Writes world `index`'s outputs from its current state; `stepped`: after a control step (else a reset).
  void Publish(int index, bool stepped);
  void MeasureContacts(int index, int* pressing_bodies);
  Scenario EpisodeScenario(std::uint64_t seed, double radius, int obstacle_count, double entrance_height) const;

  const Scenario scenario_;
  const BatchOptions options_;
  int physics_steps_ = 1;
  double control_period_ = 0.02;
  int max_episode_steps_ = 0;
  int scan_points_ = 0;
  int depth_pixels_ = 0;
  std::vector<World> worlds_;
  std::uint64_t rebuilds_ = 0;

  // Inputs.
  std::vector<float> kp_, kd_;       // N x 12, N·m/rad and N·m·s/rad, SDK order
  std::vector<float> target_speed_;  // N, m/s
  std::vector<float> heading_;       // N, rad from the centre line's tangent (straight: world yaw)
  // State as the controller sees it (LowState float32 values).
  std::vector<float> quaternion_, gyroscope_, accelerometer_, rpy_;  // N x 4, 3, 3, 3
  std::vector<float> q_, dq_, ddq_, tau_est_;                        // N x 12
  std::vector<float> foot_force_;                                    // N x 4
  std::vector<float> command_;                                       // N x 3: vx, vy, wz
  // Privileged.
  std::vector<float> scan_down_, scan_up_;  // N x scan_x x scan_y, m relative to the base
  std::vector<float> base_lin_vel_;         // N x 3, m/s, base frame
  std::vector<float> foot_contact_force_;   // N x 4 x 3, N, world frame
  std::vector<float> friction_;             // N x 2: ground, wall
  std::vector<float> added_mass_;           // N, kg
  std::vector<float> motor_strength_;       // N x 12
  // Rewards and episode.
  std::vector<float> rewards_;  // N x RewardTerm::kCount
  std::vector<std::uint8_t> done_, done_reason_;
  std::vector<float> progress_;               // N, m
  std::vector<std::int32_t> episode_step_;    // N
  std::vector<float> pipe_radius_;            // N, m (0: flat)
  std::vector<std::int32_t> obstacle_count_;  // N
  std::vector<std::uint16_t> depth_;          // N x H x W, mm
  std::vector<std::uint8_t> depth_fresh_;     // N
  std::vector<ArrayView> arrays_;

  internal::WorkerPool pool_;
};

}  // namespace burrow::sim

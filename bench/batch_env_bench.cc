// Batch environment throughput (sim_bridge/batch_env.h): policy steps per second over all worlds
// in the pipe world with 4 obstacles (pipe.yaml, r 0.4; every world its own seed, so its own
// obstacle layout), without depth and with depth at 10 Hz at the student's 87x58 and at 424x240,
// on 1 and 2 threads, for 32, 64 and 128 worlds. Privileged observations and rewards are computed
// in every step, as in training.
//
// The robots start 3 m inside the pipe (the expensive part of an episode: the feet on the staves)
// and trot in place: stand pose plus a 2 Hz, 0.1 rad wave on thighs and calves under kp 40 / kd 1,
// so the contacts change as in walking. The wave topples every robot after 4.2-7.3 s (with either
// solver, at the same instants), and a fallen robot, sinking through the feet-only floor staves,
// is not the workload to time, so episodes last 4 s: a world whose episode ends (that timeout) is
// reset at once, as a trainer would, and the reset is timed too (no recompilation: the new seed's
// obstacles are moved on the compiled model). Seeds whose obstacles
// would lie within 1 m of the spawn point are skipped: a robot spawned inside an obstacle is thrown
// and falls at once, which training (spawning on the entry platform) never sees.
//
// Physics: the reference setup, dt 0.005 x 4 per 50 Hz policy step; rows with
// "timestep_us:2000" use the shipped scenarios' dt (10 steps per policy step), rows with "duct:1"
// the box duct for the body (docs/sim.md, "Worlds"), "cg:1" MuJoCo's conjugate-gradient solver (the
// scenario default, physics.solver) and "cg:0" Newton, "tolerance_exp:N" the solver tolerance 1e-N
// (physics.tolerance; 8 is MuJoCo's default and the scenarios').
// Counters: policy_steps_per_s (all worlds, wall clock), us_per_world_step (wall time per policy
// step of one world), cpu_us_per_world_step (CPU time of the whole process, every thread, per policy
// step of one world: what a step costs a core even when other jobs share the machine), resets (per
// batch step), depth_frames_per_s. The label carries the load average at the start, since the
// machine is shared.
// Run: build/bin/batch_env_bench [--benchmark_filter=...]

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <time.h>

#include "sim_bridge/batch_env.h"

namespace {

using burrow::sim::BatchEnv;
using burrow::sim::BatchOptions;
using burrow::sim::Scenario;

constexpr double kPi = 3.14159265358979323846;
constexpr int kJoints = burrow::common::kNumJoints;

double ProcessCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// The first seed from `seed` on whose obstacles all lie more than 1 m from x.
std::uint64_t SeedClearOf(const Scenario& scenario, double x, std::uint64_t seed) {
  for (;; ++seed) {
    const burrow::sim::PipeLayout layout = burrow::sim::LayOutPipe(scenario.pipe, seed);
    bool clear = true;
    for (const auto& obstacle : layout.obstacles) clear = clear && std::fabs(obstacle.x - x) > 1.0;
    if (clear) return seed;
  }
}

std::string LoadAverage() {
  std::ifstream file("/proc/loadavg");
  std::string one, five;
  file >> one >> five;
  return "load " + one + " " + five;
}

// args: worlds, threads, depth (0 off, 1: 87x58, 2: 424x240), timestep in us, duct (0/1), cg (0/1),
// tolerance_exp (solver tolerance 1e-N)
void BM_BatchStep(benchmark::State& state) {
  const int worlds = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int depth = static_cast<int>(state.range(2));
  Scenario scenario = Scenario::FromFile(std::string(BURROW_SOURCE_DIR) + "/config/scenarios/pipe.yaml");
  scenario.timestep = static_cast<double>(state.range(3)) * 1e-6;
  if (state.range(4) != 0) scenario.pipe.wall_collision = burrow::sim::PipeOptions::WallCollision::kDuct;
  scenario.solver = state.range(5) != 0 ? Scenario::Solver::kConjugateGradient : Scenario::Solver::kNewton;
  scenario.solver_tolerance = std::pow(10.0, -static_cast<double>(state.range(6)));
  scenario.robot.spawn_x = 4.0;
  scenario.camera.width = depth == 2 ? 424 : 87;
  scenario.camera.height = depth == 2 ? 240 : 58;
  BatchOptions options;
  options.num_worlds = worlds;
  options.threads = threads;
  options.depth = depth != 0;
  options.episode_length_s = 4.0;  // before the first robot topples
  BatchEnv env(scenario, options);
  std::uint64_t next_seed = 0;
  for (int i = 0; i < worlds; ++i) {
    next_seed = SeedClearOf(scenario, scenario.robot.spawn_x, next_seed);
    env.Reset(i, next_seed++);
  }
  auto* kp = static_cast<float*>(env.FindArray("kp")->data);
  auto* kd = static_cast<float*>(env.FindArray("kd")->data);
  auto* speed = static_cast<float*>(env.FindArray("target_speed")->data);
  for (int k = 0; k < worlds * kJoints; ++k) {
    kp[k] = 40.0f;
    kd[k] = 1.0f;
  }
  for (int i = 0; i < worlds; ++i) speed[i] = 0.5f;
  const auto* done = static_cast<const std::uint8_t*>(env.FindArray("done")->data);
  const auto* fresh = static_cast<const std::uint8_t*>(env.FindArray("depth_fresh")->data);

  // One second of the wave (50 policy steps at 50 Hz, two periods), precomputed.
  const burrow::common::JointVector& stand = env.world(0).robot().Pose("stand");
  constexpr int kFrames = 50;
  std::vector<float> targets(static_cast<std::size_t>(kFrames) * worlds * kJoints);
  for (int f = 0; f < kFrames; ++f) {
    for (int i = 0; i < worlds; ++i) {
      for (int j = 0; j < kJoints; ++j) {
        const int leg = j / 3;  // FR, FL, RR, RL: trot pairs FR+RL and FL+RR
        const double phase = 2.0 * kPi * (2.0 * f / kFrames + (leg == 1 || leg == 2 ? 0.5 : 0.0) + 0.1 * i);
        targets[(static_cast<std::size_t>(f) * worlds + i) * kJoints + j] =
            static_cast<float>(stand[j] + (j % 3 == 0 ? 0.0 : 0.1 * std::sin(phase)));
      }
    }
  }

  const std::string load = LoadAverage();
  long steps = 0, resets = 0, frames = 0;
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    const float* q = &targets[static_cast<std::size_t>(steps % kFrames) * worlds * kJoints];
    if (env.Step(q)) {
      state.SkipWithError("step refused its input");
      break;
    }
    ++steps;
    for (int i = 0; i < worlds; ++i) {
      frames += fresh[i];
      if (done[i]) {
        next_seed = SeedClearOf(scenario, scenario.robot.spawn_x, next_seed);
        env.Reset(i, next_seed++);
        ++resets;
      }
    }
  }
  const double cpu_seconds = ProcessCpuSeconds() - cpu_start;
  const double iterations = static_cast<double>(state.iterations());
  state.counters["cpu_us_per_world_step"] = cpu_seconds * 1e6 / (iterations * worlds);
  state.counters["policy_steps_per_s"] = benchmark::Counter(iterations * worlds, benchmark::Counter::kIsRate);
  state.counters["us_per_world_step"] = benchmark::Counter(
      iterations * worlds * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["resets"] =
      benchmark::Counter(static_cast<double>(resets), benchmark::Counter::kAvgIterations);
  state.counters["depth_frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.SetLabel(load);
}

void Arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"worlds", "threads", "depth", "timestep_us", "duct", "cg", "tolerance_exp"});
  for (const int depth : {0, 1, 2}) {
    for (const int threads : {1, 2}) {
      for (const int worlds : {32, 64, 128}) b->Args({worlds, threads, depth, 5000, 0, 1, 8});  // as shipped
    }
  }
  for (const int threads : {1, 2}) {
    b->Args({64, threads, 0, 2000, 0, 1, 8});  // the shipped scenarios' timestep
    for (const int depth : {0, 1}) {
      b->Args({64, threads, depth, 5000, 0, 0, 8});  // Newton
      b->Args({64, threads, depth, 5000, 1, 0, 8});  // box duct for the body, Newton
      b->Args({64, threads, depth, 5000, 1, 1, 8});  // duct, CG (the trainers' physics)
      b->Args({64, threads, depth, 5000, 0, 1, 4});  // tolerance 1e-4
      b->Args({64, threads, depth, 5000, 1, 1, 4});  // duct, tolerance 1e-4
    }
  }
}
BENCHMARK(BM_BatchStep)->Apply(Arguments)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();

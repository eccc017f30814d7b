// burrow-sim speed: simulated seconds per wall second (headless, stepped as fast as possible) of
// the Go2 standing under a stand-pose PD, flat floor vs the pipe with 4 obstacles (robot inside
// the pipe; world 1 exact staves, world 3 the box duct for the body), without depth and with the
// D435 rendered at 10 Hz; and the cost of one depth frame (world 2: from the platform, looking
// into the pipe entrance; world 4: pipe_reducer_sand.yaml, standing 1 m before the reducer's
// transition and looking into it; world 5: pipe_bend.yaml, standing 1 m before the bend).
// Counters: sim_s_per_wall_s (realtime factor), us_per_physics_step, us_per_frame.

#include <string>

#include <benchmark/benchmark.h>

#include "sim_bridge/sim_robot.h"

namespace {

using burrow::sim::MotorCommand;
using burrow::sim::Scenario;
using burrow::sim::SimRobot;

enum World { kFlat, kPipeInside, kPipePlatform, kPipeInsideDuct, kPipeBeforeReducer, kPipeBeforeBend };

Scenario MakeScenario(World world, int width, int height) {
  const std::string dir = std::string(BURROW_SOURCE_DIR) + "/config/scenarios/";
  const char* file = world == kFlat                ? "flat.yaml"
                     : world == kPipeBeforeReducer ? "pipe_reducer_sand.yaml"
                     : world == kPipeBeforeBend    ? "pipe_bend.yaml"
                                                   : "pipe.yaml";
  Scenario scenario = Scenario::FromFile(dir + file);
  if (world == kPipeInside || world == kPipeInsideDuct) scenario.robot.spawn_x = 4.0;  // 3 m in
  if (world == kPipeBeforeReducer) scenario.robot.spawn_x = 8.0;  // transition at x 9-9.5
  if (world == kPipeBeforeBend) scenario.robot.spawn_x = 6.0;     // bend from x 7
  if (world == kPipeInsideDuct) {
    scenario.pipe.wall_collision = burrow::sim::PipeOptions::WallCollision::kDuct;
  }
  scenario.camera.width = width;
  scenario.camera.height = height;
  return scenario;
}

void HoldStandPose(SimRobot& robot) {
  MotorCommand command;
  const auto& stand = robot.robot().Pose("stand");
  for (int i = 0; i < burrow::common::kNumJoints; ++i) {
    command.mode[i] = 1;
    command.target.q[i] = stand[i];
    command.target.kp[i] = 60.0;
    command.target.kd[i] = 5.0;
  }
  robot.SetCommand(command);
}

// One iteration = one simulated second.
void BM_SimulatedSecond(benchmark::State& state) {
  const auto world = static_cast<World>(state.range(0));
  const bool depth = state.range(1) != 0;
  SimRobot robot(MakeScenario(world, 424, 240));
  HoldStandPose(robot);
  robot.Step(250);  // settle on the feet first
  const int steps = static_cast<int>(1.0 / robot.scenario().timestep);
  int frames = 0;
  for (auto _ : state) {
    for (int s = 0; s < steps; ++s) {
      if (depth && robot.depth_due()) {
        robot.RenderDepth();
        ++frames;
      }
      robot.Step(1);
    }
  }
  if (robot.failed()) state.SkipWithError(robot.failure());
  const double iterations = static_cast<double>(state.iterations());
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(iterations, benchmark::Counter::kIsRate);
  state.counters["us_per_physics_step"] = benchmark::Counter(
      iterations * steps * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["depth_frames"] = frames;
}
BENCHMARK(BM_SimulatedSecond)
    ->ArgNames({"world", "depth10hz"})
    ->Args({kFlat, 0})
    ->Args({kFlat, 1})
    ->Args({kPipeInside, 0})
    ->Args({kPipeInside, 1})
    ->Args({kPipeInsideDuct, 0})
    ->Args({kPipeInsideDuct, 1})
    ->Args({kPipeBeforeBend, 0})
    ->Args({kPipeBeforeBend, 1})
    ->Unit(benchmark::kMillisecond);

// One iteration = one depth frame from the standing robot's head camera.
void BM_DepthFrame(benchmark::State& state) {
  const auto world = static_cast<World>(state.range(0));
  SimRobot robot(MakeScenario(world, static_cast<int>(state.range(1)), static_cast<int>(state.range(2))));
  HoldStandPose(robot);
  robot.Step(250);
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot.RenderDepth().depth_mm().data());
  }
  state.counters["us_per_frame"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_ray"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * state.range(1) * state.range(2) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DepthFrame)
    ->ArgNames({"world", "width", "height"})
    ->Args({kFlat, 424, 240})
    ->Args({kPipeInside, 424, 240})
    ->Args({kPipePlatform, 424, 240})
    ->Args({kPipeBeforeReducer, 424, 240})
    ->Args({kPipeBeforeBend, 424, 240})
    ->Args({kFlat, 87, 58})
    ->Args({kPipeInside, 87, 58})
    ->Args({kPipeBeforeReducer, 87, 58})
    ->Args({kPipeBeforeBend, 87, 58})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

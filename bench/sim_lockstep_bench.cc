// burrow-sim in lockstep against a trivial controller (constant stand-pose PD, answering each
// LowState at once): the simulator's realtime factor over the real DDS round trip, flat and pipe
// (shipped scenarios: 424x240 depth at 10 Hz). Needs BURROW_BUILD_TESTS for the process helper.
//   build/bin/sim_lockstep_bench
// Counters: realtime_factor (burrow-sim's own, from its first answered LowState), period_us (wall
// per 20 ms control period).

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include <benchmark/benchmark.h>

#include "common/robot_model.h"
#include "drivers/dds/crc.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/participant.h"
#include "drivers/dds/state_conversion.h"
#include "tests/drivers/dds/peer_process.h"

namespace dds = burrow::drivers::dds;

namespace {

constexpr double kSimSeconds = 20.0;

double JsonNumber(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\":");
  return pos == std::string::npos ? 0.0 : std::strtod(json.c_str() + pos + key.size() + 3, nullptr);
}

void BM_Lockstep(benchmark::State& state, const char* scenario) {
  const auto& stand =
      burrow::common::RobotModel::FromConfig(BURROW_SOURCE_DIR "/config/robots/go2/robot.yaml").Pose("stand");
  burrow::common::JointCommand command;
  for (int i = 0; i < burrow::common::kNumJoints; ++i) {
    command.q[i] = stand[i];
    command.kp[i] = 60.0;
    command.kd[i] = 5.0;
  }
  dds::LowCmdBuilder builder;
  dds::SetTargets(command, &builder);
  const std::uint32_t domain = dds::testing::UniqueDomain(40);
  for (auto _ : state) {
    dds::Participant participant(dds::ParticipantConfig{domain, "lo"});
    dds::LatestReader<dds::LowState> states(participant, dds::kTopicLowState);
    dds::LowCmdWriter writer(participant);
    dds::testing::PeerProcess sim(
        BURROW_BINARY_DIR "/bin/burrow-sim",
        {"--scenario", std::string(BURROW_SOURCE_DIR "/config/scenarios/") + scenario, "--domain",
         std::to_string(domain), "--duration", std::to_string(kSimSeconds)});
    const auto last_tick = static_cast<std::uint32_t>(kSimSeconds * 1000.0);
    std::uint64_t seen = 0;
    dds::Stamped<dds::LowState> sample;
    for (;;) {
      if (!states.ReadLatest(&sample) || sample.sequence == seen) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        continue;
      }
      seen = sample.sequence;
      if (sample.msg.tick >= last_tick) break;
      dds::LowCmd message = builder.Build();
      message.reserve = sample.msg.tick;
      message.crc = dds::LowCmdCrc(message);
      writer.Write(message);
    }
    std::string output;
    sim.Wait(&output);
    state.counters["realtime_factor"] = JsonNumber(output, "realtime_factor");
    state.counters["period_us"] = 1e6 * JsonNumber(output, "wall_time_s") / (kSimSeconds * 50.0);
  }
}
BENCHMARK_CAPTURE(BM_Lockstep, flat, "flat.yaml")->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_Lockstep, pipe, "pipe.yaml")->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

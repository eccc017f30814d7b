// DDS wire-layer costs: LowCmd build + CRC (per control cycle) and publish -> receive latency over
// loopback between two processes (burrow here, tests' dds_loopback_peer in pong mode).
//   build/bin/dds_bench            (the latency benchmark needs BURROW_BUILD_TESTS for the peer)

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "drivers/dds/crc.h"
#include "drivers/dds/latest_reader.h"
#include "drivers/dds/low_cmd.h"
#include "drivers/dds/participant.h"
#include "tests/drivers/dds/peer_process.h"

namespace dds = burrow::drivers::dds;
using Clock = std::chrono::steady_clock;

namespace {

std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
}

void BM_LowCmdBuildWithCrc(benchmark::State& state) {
  dds::LowCmdBuilder builder;
  float q = 0.0f;
  for (auto _ : state) {
    for (int i = 0; i < dds::kUsedMotors; ++i)
      builder.SetTarget(i, dds::MotorTarget{q, 0.0f, 20.0f, 0.5f, 0.0f});
    benchmark::DoNotOptimize(builder.Build().crc);
    q += 1e-6f;
  }
}
BENCHMARK(BM_LowCmdBuildWithCrc);

void BM_LowCmdCrc(benchmark::State& state) {
  dds::LowCmd cmd = dds::IdleLowCmd();
  for (auto _ : state) {
    benchmark::DoNotOptimize(dds::LowCmdCrc(cmd));
    cmd.reserve++;
  }
}
BENCHMARK(BM_LowCmdCrc);

void BM_LowStateCrc(benchmark::State& state) {
  dds::LowState s{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(dds::LowStateCrc(s));
    s.tick++;
  }
}
BENCHMARK(BM_LowStateCrc);

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

// One iteration: LowCmd out (bench -> peer), LowState back (peer -> bench). Both one-way times are
// measured on the shared CLOCK_MONOTONIC of this machine.
void BM_LoopbackLatency(benchmark::State& state) {
  namespace t = dds::testing;
  const std::uint32_t domain = t::UniqueDomain(91);
  dds::Participant participant(dds::ParticipantConfig{domain, "lo"});
  dds::LowCmdWriter writer(participant);
  dds::LatestReader<dds::LowState> reader(participant, dds::kTopicLowState, dds::CheckOptions{false});
  t::PeerProcess peer(t::PeerPath(), {"pong", std::to_string(domain), "120"});
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while ((writer.matched_readers() == 0 || reader.matched_writers() == 0) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (writer.matched_readers() == 0 || reader.matched_writers() == 0) {
    state.SkipWithError("pong peer not discovered (is tests/dds_loopback_peer built?)");
    return;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  std::vector<double> lowcmd_us, lowstate_us;
  dds::LowCmdBuilder builder;
  std::uint32_t tick = 0;
  for (auto _ : state) {
    dds::LowCmd cmd = builder.Build();
    const std::uint64_t sent = NowNs();
    cmd.reserve = ++tick;
    cmd.sn[0] = static_cast<std::uint32_t>(sent);
    cmd.sn[1] = static_cast<std::uint32_t>(sent >> 32);
    cmd.crc = dds::LowCmdCrc(cmd);
    writer.Write(cmd);
    dds::Stamped<dds::LowState> back;
    const auto give_up = Clock::now() + std::chrono::seconds(1);
    while (!(reader.ReadLatest(&back) && back.msg.tick == tick)) {
      if (Clock::now() > give_up) break;
      std::this_thread::yield();
    }
    if (back.msg.tick != tick) continue;  // lost (best effort): not a latency sample
    const std::uint64_t peer_received = back.msg.version[0] | (std::uint64_t{back.msg.version[1]} << 32);
    lowcmd_us.push_back((static_cast<double>(peer_received) - static_cast<double>(sent)) / 1e3);
    lowstate_us.push_back((static_cast<double>(back.receive_ns) - static_cast<double>(peer_received)) / 1e3);
  }
  state.counters["lowcmd_p50_us"] = Percentile(lowcmd_us, 0.5);
  state.counters["lowcmd_p99_us"] = Percentile(lowcmd_us, 0.99);
  state.counters["lowstate_p50_us"] = Percentile(lowstate_us, 0.5);
  state.counters["lowstate_p99_us"] = Percentile(lowstate_us, 0.99);
  state.counters["lost"] = static_cast<double>(state.iterations()) - static_cast<double>(lowcmd_us.size());
}
BENCHMARK(BM_LoopbackLatency)->Iterations(3000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

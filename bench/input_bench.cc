// Joystick costs per control cycle: Joystick::Update (SeqLock read + shaping + combos) and the
// decoding of LowState's wireless_remote bytes.
//   build/bin/input_bench

#include <cstring>

#include <benchmark/benchmark.h>
#include <unistd.h>

#include "drivers/input/evdev_gamepad_source.h"
#include "drivers/input/go2_remote.h"
#include "drivers/input/joystick.h"

namespace input = burrow::drivers::input;

namespace {

// Update() on the live path: an evdev source whose "device" is a quiet pipe (centred pad, the
// reader thread keeps it fresh), heading hold on.
void BM_JoystickUpdate(benchmark::State& state) {
  int fds[2];
  if (pipe(fds) != 0) {
    state.SkipWithError("pipe failed");
    return;
  }
  bool handed_out = false;
  input::EvdevGamepadSource source(input::EvdevOptions{}, [&](input::EvdevDevice* device) {
    if (handed_out) return false;
    handed_out = true;
    device->fd = fds[0];
    device->name = "quiet pipe";
    return true;
  });
  input::ShaperConfig config;
  config.heading_hold = true;
  input::Joystick joystick(source, config);
  double yaw = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(joystick.Update(burrow::common::MonotonicNs(), yaw).command.vx);
    yaw += 1e-6;
  }
  state.SetLabel(input::ToString(joystick.Update(burrow::common::MonotonicNs(), yaw).status));
  close(fds[1]);
}
BENCHMARK(BM_JoystickUpdate);

void BM_DecodeWirelessRemote(benchmark::State& state) {
  std::uint8_t bytes[input::kWirelessRemoteBytes] = {};
  const float ly = 0.5f;
  std::memcpy(&bytes[20], &ly, sizeof(ly));
  input::GamepadState pad;
  for (auto _ : state) {
    benchmark::DoNotOptimize(input::DecodeWirelessRemote(bytes, &pad));
    bytes[2] ^= 1;
  }
}
BENCHMARK(BM_DecodeWirelessRemote);

}  // namespace

BENCHMARK_MAIN();

// Depth preprocessing cost per frame (policy/depth_preprocessor.h): DepthPreprocessor::Process for
// a D435 424x240 frame (EP-style crop: bottom 8, sides 16) to the pipe student's 58x87, for every
// interpolation x invalid fill, and for 848x480 without crop. The frame is a smooth ramp with 10%
// scattered holes and a hole block, as a real frame has. Target: < 200 us for 424x240 (issue 7).
//   build/bin/depth_bench

#include <cstdint>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "policy/depth_preprocessor.h"

namespace policy = burrow::policy;

namespace {

std::vector<std::uint16_t> Frame(int width, int height) {
  std::vector<std::uint16_t> counts(static_cast<std::size_t>(width) * height);
  std::uint32_t seed = 12345;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      seed = seed * 1664525u + 1013904223u;
      const bool hole =
          (seed >> 24) < 26 || (r > height / 3 && r < height / 2 && c > width / 2 && c < width * 2 / 3);
      counts[r * width + c] =
          hole ? 0 : static_cast<std::uint16_t>(300 + 2500 * c / width + 400 * r / height);
    }
  }
  return counts;
}

// Args: index into kInterpolations, into kInvalidFills, camera width (424: cropped as the pipe student; 848: no crop).
void BM_DepthPreprocess(benchmark::State& state) {
  policy::DepthSpec spec;
  const auto& [interpolation_name, interpolation] = policy::kInterpolations[state.range(0)];
  const auto& [fill_name, fill] = policy::kInvalidFills[state.range(1)];
  spec.interpolation = interpolation;
  spec.invalid_fill = fill;
  spec.camera_width = static_cast<int>(state.range(2));
  spec.camera_height = spec.camera_width * 240 / 424;
  if (spec.camera_width == 424) {
    spec.crop_bottom = 8;
    spec.crop_left = spec.crop_right = 16;
  }
  policy::DepthPreprocessor pre(spec);
  const auto frame = Frame(spec.camera_width, spec.camera_height);
  std::vector<float> out(pre.output_size());
  for (auto _ : state) {
    pre.Process(frame.data(), spec.camera_width, spec.camera_height, 0.001, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(std::string(interpolation_name) + " " + fill_name);
}
BENCHMARK(BM_DepthPreprocess)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}, {424}})
    ->ArgsProduct({{0, 1, 2}, {0, 2}, {848}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
BENCHMARK_MAIN();

// Golden depth preprocessing: DepthPreprocessor against tools/depth_reference.py (numpy, float64)
// on the frames make_depth_fixtures.py writes into the build tree — synthetic frames for every
// interpolation x invalid fill over several cameras, crops and sizes, smoothing/delay sequences,
// and (with BURROW_BUILD_SIM) burrow-sim's simulated D435 in the pipe.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "policy/depth_preprocessor.h"

namespace burrow::policy {
namespace {

const std::string kGoldenDir = BURROW_BINARY_DIR "/golden/depth/";
constexpr double kTolerance = 1e-5;  // absolute, on the policy's output values

const nlohmann::json& Manifest() {
  static const nlohmann::json manifest = [] {
    std::ifstream file(kGoldenDir + "manifest.json");
    if (!file) ADD_FAILURE() << "no " << kGoldenDir << "manifest.json (ctest fixture depth_golden_generate)";
    return file ? nlohmann::json::parse(file) : nlohmann::json{{"cases", nlohmann::json::array()}};
  }();
  return manifest;
}

template <typename T>
std::vector<T> ReadRaw(const std::string& name, std::size_t count) {
  std::vector<T> values(count);
  std::ifstream file(kGoldenDir + name, std::ios::binary);
  file.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(count * sizeof(T)));
  EXPECT_TRUE(file && file.peek() == EOF) << name << " does not hold " << count << " values";
  return values;
}

// The value `name` stands for in `names` (kInterpolations, kInvalidFills); fails the test if none.
template <typename Enum, std::size_t N>
Enum Named(const std::pair<const char*, Enum> (&names)[N], const std::string& name) {
  for (const auto& [known, value] : names) {
    if (name == known) return value;
  }
  ADD_FAILURE() << "unknown name '" << name << "'";
  return names[0].second;
}

// The manifest's spec: depth_reference.DepthSpec's fields, named as DepthSpec's.
DepthSpec SpecFrom(const nlohmann::json& j) {
  DepthSpec s;
  s.camera_width = j.at("camera_width");
  s.camera_height = j.at("camera_height");
  s.horizontal_fov_deg = j.at("horizontal_fov_deg");
  s.fov_tolerance_deg = j.at("fov_tolerance_deg");
  s.crop_top = j.at("crop_top");
  s.crop_bottom = j.at("crop_bottom");
  s.crop_left = j.at("crop_left");
  s.crop_right = j.at("crop_right");
  s.output_height = j.at("output_height");
  s.output_width = j.at("output_width");
  s.interpolation = Named(kInterpolations, j.at("interpolation"));
  s.invalid_fill = Named(kInvalidFills, j.at("invalid_fill"));
  s.near_m = j.at("near_m");
  s.far_m = j.at("far_m");
  s.output_min = j.at("output_min");
  s.output_max = j.at("output_max");
  s.temporal_alpha = j.at("temporal_alpha");
  s.delay_frames = j.at("delay_frames");
  return s;
}

// Runs one manifest case: its frames in order through one preprocessor.
void CheckCase(const nlohmann::json& c) {
  const std::string name = c.at("name");
  const DepthSpec spec = SpecFrom(c.at("spec"));
  DepthPreprocessor pre(spec);
  if (c.contains("fx")) {
    EXPECT_EQ(pre.CheckCamera(spec.camera_width, spec.camera_height, c.at("fx")), "");
  }
  const int frames = c.at("frames");
  const std::size_t in = static_cast<std::size_t>(spec.camera_width) * spec.camera_height;
  const std::size_t out = pre.output_size();
  const auto counts = ReadRaw<std::uint16_t>(c.at("counts"), frames * in);
  const auto expected = ReadRaw<double>(c.at("expected"), frames * out);
  std::vector<float> output(out);
  double worst = 0.0;
  for (int k = 0; k < frames; ++k) {
    const DepthFrameStats stats =
        pre.Process(&counts[k * in], spec.camera_width, spec.camera_height, c.at("unit"), output.data());
    ASSERT_EQ(stats.status, DepthFrameStatus::kOk);
    EXPECT_NEAR(stats.valid_fraction, c.at("valid_fraction")[k].get<double>(), 1e-12) << "frame " << k;
    for (std::size_t i = 0; i < out; ++i) {
      const double error = std::abs(output[i] - expected[k * out + i]);
      worst = std::max(worst, error);
      ASSERT_LE(error, kTolerance) << "frame " << k << " pixel (" << i / spec.output_width << ", "
                                   << i % spec.output_width << "): " << output[i] << " vs "
                                   << expected[k * out + i];
    }
  }
  std::ostringstream worst_text;
  worst_text << std::scientific << std::setprecision(2) << worst;
  ::testing::Test::RecordProperty(name, worst_text.str());  // in the XML report (--gtest_output=xml)
}

// Runs every manifest case whose name starts with `prefix`; returns how many there were.
int CheckCases(const std::string& prefix) {
  int checked = 0;
  for (const auto& c : Manifest().at("cases")) {
    const std::string name = c.at("name");
    if (name.rfind(prefix, 0) != 0) continue;
    SCOPED_TRACE(name);
    CheckCase(c);
    ++checked;
  }
  return checked;
}

TEST(DepthGolden, SyntheticFramesMatchTheReferenceForEveryInterpolationAndFill) {
  // 7 cameras x 3 interpolations x 3 fills.
  int checked = 0;
  for (const char* camera : {"extreme_parkour_", "d435_424x240_", "d435_848x480_", "upscale_", "mixed_axes_",
                             "identity_", "odd_small_"})
    checked += CheckCases(camera);
  EXPECT_EQ(checked, 63);
}

TEST(DepthGolden, SmoothedAndDelayedSequencesMatchTheReference) { EXPECT_EQ(CheckCases("sequence_"), 12); }

TEST(DepthGolden, SimulatedPipeFramesMatchTheReference) {
#ifdef BURROW_DEPTH_PIPE_FRAMES
  EXPECT_EQ(CheckCases("pipe_"), 18);  // entrance and inside x 3 x 3
#else
  GTEST_SKIP() << "built without BURROW_BUILD_SIM: no simulated pipe frames";
#endif
}

}  // namespace
}  // namespace burrow::policy

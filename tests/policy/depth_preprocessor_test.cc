#include "policy/depth_preprocessor.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy {
namespace {

using ::burrow::test_support::ThrownMessage;

constexpr double kPi = 3.14159265358979323846;
constexpr double kUnit = 0.001;  // m per count, the D435 default
constexpr float kTol = 1e-6f;    // float arithmetic on values of order 1

// A camera of `width` x `height` whose output is the same size, clipped to [0.1, 2] m and mapped
// to [-0.5, 0.5].
DepthSpec SameSizeSpec(int width, int height) {
  DepthSpec spec;
  spec.camera_width = spec.output_width = width;
  spec.camera_height = spec.output_height = height;
  spec.near_m = 0.1;
  spec.far_m = 2.0;
  return spec;
}

// The spec's output value for `metres`, as docs/depth.md defines it.
float Mapped(const DepthSpec& spec, double metres) {
  const double d = std::min(std::max(metres, spec.near_m), spec.far_m);
  return static_cast<float>(spec.output_min + (d - spec.near_m) * (spec.output_max - spec.output_min) /
                                                  (spec.far_m - spec.near_m));
}

// Output values in metres (the identity map over [0, 100] m), for checking resampling weights.
DepthSpec MetresSpec(int in_width, int in_height, int out_width, int out_height,
                     DepthInterpolation interpolation) {
  DepthSpec spec;
  spec.camera_width = in_width;
  spec.camera_height = in_height;
  spec.output_width = out_width;
  spec.output_height = out_height;
  spec.interpolation = interpolation;
  spec.near_m = spec.output_min = 0.0;
  spec.far_m = spec.output_max = 100.0;
  return spec;
}

std::vector<float> ProcessOne(DepthPreprocessor& pre, const std::vector<std::uint16_t>& counts,
                              DepthFrameStats* stats = nullptr) {
  std::vector<float> out(pre.output_size(), std::nanf(""));
  const DepthFrameStats s =
      pre.Process(counts.data(), pre.spec().camera_width, pre.spec().camera_height, kUnit, out.data());
  EXPECT_EQ(s.status, DepthFrameStatus::kOk) << ToString(s.status);
  if (stats) *stats = s;
  return out;
}

// --- spec validation -------------------------------------------------------------------------

struct BadSpec {
  const char* what;
  std::function<void(DepthSpec&)> change;
  const char* field;  // named in the message
  const char* value;  // the offending value, as printed
};

class DepthSpecValidation : public ::testing::TestWithParam<BadSpec> {};

TEST_P(DepthSpecValidation, ThrowsNamingFieldAndValue) {
  DepthSpec spec = SameSizeSpec(424, 240);
  GetParam().change(spec);
  SCOPED_TRACE(GetParam().what);  // the test's name has only the case's index
  const std::string message = ThrownMessage<std::invalid_argument>([&] { DepthPreprocessor pre(spec); });
  EXPECT_NE(message.find(GetParam().field), std::string::npos) << message;
  EXPECT_NE(message.find(GetParam().value), std::string::npos) << message;
}

const BadSpec kBadSpecs[] = {
    {"zero camera width", [](DepthSpec& s) { s.camera_width = 0; }, "camera_width", "0"},
    {"negative camera height", [](DepthSpec& s) { s.camera_height = -5; }, "camera_height", "-5"},
    {"fov of 180 deg", [](DepthSpec& s) { s.horizontal_fov_deg = 180; }, "horizontal_fov_deg", "180"},
    {"negative fov tolerance", [](DepthSpec& s) { s.fov_tolerance_deg = -1; }, "fov_tolerance_deg", "-1"},
    {"negative crop", [](DepthSpec& s) { s.crop_left = -2; }, "crop_left", "-2"},
    {"crop taller than the image", [](DepthSpec& s) { s.crop_top = 200, s.crop_bottom = 40; },
     "crop_top + crop_bottom", "240"},
    {"crop wider than the image", [](DepthSpec& s) { s.crop_left = 400, s.crop_right = 30; },
     "crop_left + crop_right", "424"},
    {"zero output height", [](DepthSpec& s) { s.output_height = 0; }, "output_height", "0"},
    {"negative output width", [](DepthSpec& s) { s.output_width = -87; }, "output_width", "-87"},
    {"negative near", [](DepthSpec& s) { s.near_m = -0.1; }, "near_m", "-0.1"},
    {"far equal to near", [](DepthSpec& s) { s.far_m = 0.1; }, "far_m", "0.1"},
    {"far below near", [](DepthSpec& s) { s.far_m = 0.05; }, "far_m", "0.05"},
    {"infinite far", [](DepthSpec& s) { s.far_m = INFINITY; }, "far_m", "inf"},
    {"NaN output_min", [](DepthSpec& s) { s.output_min = NAN; }, "output_min", "nan"},
    {"empty output range", [](DepthSpec& s) { s.output_min = s.output_max = 0.25; }, "output_max", "0.25"},
    {"alpha 0", [](DepthSpec& s) { s.temporal_alpha = 0; }, "temporal_alpha", "0"},
    {"alpha above 1", [](DepthSpec& s) { s.temporal_alpha = 1.5; }, "temporal_alpha", "1.5"},
    {"negative delay", [](DepthSpec& s) { s.delay_frames = -1; }, "delay_frames", "-1"},
    {"unknown fill", [](DepthSpec& s) { s.invalid_fill = static_cast<InvalidFill>(7); }, "invalid_fill", "7"},
    {"unknown interpolation", [](DepthSpec& s) { s.interpolation = static_cast<DepthInterpolation>(9); },
     "interpolation", "9"},
};
INSTANTIATE_TEST_SUITE_P(BadFields, DepthSpecValidation, ::testing::ValuesIn(kBadSpecs));

TEST(DepthPreprocessor, AcceptsTheExtremeParkourSpec) {
  // EP: 106 x 60 render, [:-2, 4:-4] crop, 58 x 87 output, [0, 2] m -> [-0.5, 0.5].
  DepthSpec spec;
  spec.camera_width = 106;
  spec.camera_height = 60;
  spec.horizontal_fov_deg = 87;
  spec.crop_bottom = 2;
  spec.crop_left = spec.crop_right = 4;
  EXPECT_NO_THROW(DepthPreprocessor{spec});
}

// --- CheckCamera -----------------------------------------------------------------------------

double FxFor(int width, double hfov_deg) { return width / (2.0 * std::tan(hfov_deg / 2 * kPi / 180)); }

TEST(DepthPreprocessorCheckCamera, AcceptsTheTrainedCameraWithinTolerance) {
  DepthSpec spec = SameSizeSpec(424, 240);
  spec.horizontal_fov_deg = 87;
  const DepthPreprocessor pre(spec);
  EXPECT_EQ(pre.CheckCamera(424, 240, FxFor(424, 87)), "");
  EXPECT_EQ(pre.CheckCamera(424, 240, FxFor(424, 89.5)), "");
}

TEST(DepthPreprocessorCheckCamera, RefusesAnotherSize) {
  DepthSpec spec = SameSizeSpec(424, 240);
  const std::string reason = DepthPreprocessor(spec).CheckCamera(640, 480, FxFor(640, 87));
  EXPECT_NE(reason.find("640x480"), std::string::npos) << reason;
  EXPECT_NE(reason.find("424x240"), std::string::npos) << reason;
}

TEST(DepthPreprocessorCheckCamera, RefusesANarrowerFieldOfView) {
  // A 4:3 mode's intrinsics on a policy trained at 87 deg (the 640x480 mode is ~69 deg wide).
  DepthSpec spec = SameSizeSpec(640, 480);
  spec.horizontal_fov_deg = 87;
  const DepthPreprocessor pre(spec);
  const std::string reason = pre.CheckCamera(640, 480, FxFor(640, 69));
  EXPECT_NE(reason.find("field of view is 69"), std::string::npos) << reason;
  EXPECT_NE(reason.find("87"), std::string::npos) << reason;
  EXPECT_NE(pre.CheckCamera(640, 480, FxFor(640, 90.5)), "");
  EXPECT_NE(pre.CheckCamera(640, 480, 0.0), "");
}

TEST(DepthPreprocessorCheckCamera, IgnoresFocalLengthWhenFovIsUnset) {
  const DepthPreprocessor pre(SameSizeSpec(424, 240));
  EXPECT_EQ(pre.CheckCamera(424, 240, 1.0), "");
}

// --- per-frame edge cases --------------------------------------------------------------------

TEST(DepthPreprocessor, AllZeroFrameGivesEachFillRulesValue) {
  for (const auto& [fill_name, fill] : kInvalidFills) {
    for (const auto& [interpolation_name, interpolation] : kInterpolations) {
      DepthSpec spec;
      spec.camera_width = 106;
      spec.camera_height = 60;
      spec.crop_bottom = 2;
      spec.crop_left = spec.crop_right = 4;
      spec.near_m = 0.2;
      spec.invalid_fill = fill;
      spec.interpolation = interpolation;
      DepthPreprocessor pre(spec);
      DepthFrameStats stats;
      const auto out = ProcessOne(pre, std::vector<std::uint16_t>(106 * 60, 0), &stats);
      // far_clip and farthest_neighbour (no valid neighbour anywhere): far; near_clip: near.
      const float expected = fill == InvalidFill::kNearClip ? -0.5f : 0.5f;
      for (float v : out) ASSERT_NEAR(v, expected, kTol) << fill_name << ", " << interpolation_name;
      EXPECT_EQ(stats.valid_pixels, 0);
      EXPECT_EQ(stats.roi_pixels, 98 * 58);
      EXPECT_EQ(stats.valid_fraction, 0.0);
    }
  }
}

TEST(DepthPreprocessor, AllBeyondFarFrameReadsFarEverywhere) {
  for (const auto& [interpolation_name, interpolation] : kInterpolations) {
    DepthSpec spec = MetresSpec(424, 240, 87, 58, interpolation);
    spec.far_m = 2.0;
    spec.output_min = -0.5;
    spec.output_max = 0.5;
    DepthPreprocessor pre(spec);
    DepthFrameStats stats;
    const auto out = ProcessOne(pre, std::vector<std::uint16_t>(424 * 240, 5000), &stats);  // 5 m
    for (float v : out) ASSERT_NEAR(v, 0.5f, kTol);
    EXPECT_EQ(stats.valid_fraction, 1.0);
  }
}

TEST(DepthPreprocessor, SameSizeWithoutCropIsTheIdentityUpToClipAndMap) {
  const int w = 87, h = 58;
  std::vector<std::uint16_t> counts(w * h);
  for (int i = 0; i < w * h; ++i)
    counts[i] = static_cast<std::uint16_t>(50 + (i * 7919) % 2500);  // 0.05..2.55 m
  for (const auto& [interpolation_name, interpolation] : kInterpolations) {
    DepthSpec spec = SameSizeSpec(w, h);
    spec.interpolation = interpolation;
    DepthPreprocessor pre(spec);
    const auto out = ProcessOne(pre, counts);
    for (int i = 0; i < w * h; ++i) ASSERT_NEAR(out[i], Mapped(spec, counts[i] * kUnit), kTol) << i;
  }
}

TEST(DepthPreprocessor, SingleValidPixelSpreadsOnlyToItsFourNeighbours) {
  const int w = 7, h = 5;
  std::vector<std::uint16_t> counts(w * h, 0);
  counts[2 * w + 3] = 1000;  // 1 m at row 2, column 3
  DepthSpec spec = SameSizeSpec(w, h);
  spec.interpolation = DepthInterpolation::kNearest;
  DepthPreprocessor pre(spec);
  DepthFrameStats stats;
  const auto out = ProcessOne(pre, counts, &stats);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const bool plus = std::abs(r - 2) + std::abs(c - 3) <= 1;
      EXPECT_NEAR(out[r * w + c], plus ? Mapped(spec, 1.0) : 0.5f, kTol) << r << "," << c;
    }
  }
  EXPECT_EQ(stats.valid_pixels, 1);
  EXPECT_NEAR(stats.valid_fraction, 1.0 / (w * h), 1e-15);
}

TEST(DepthPreprocessor, SingleValidPixelWithFarClipStaysAlone) {
  const int w = 7, h = 5;
  std::vector<std::uint16_t> counts(w * h, 0);
  counts[2 * w + 3] = 1000;
  DepthSpec spec = SameSizeSpec(w, h);
  spec.invalid_fill = InvalidFill::kFarClip;
  DepthPreprocessor pre(spec);
  const auto out = ProcessOne(pre, counts);
  for (int i = 0; i < w * h; ++i) EXPECT_NEAR(out[i], i == 2 * w + 3 ? Mapped(spec, 1.0) : 0.5f, kTol) << i;
}

TEST(DepthPreprocessor, FarthestNeighbourUsesTheUnfilledFrameAroundTheCrop) {
  // 5 x 5 frame, 1-pixel crop all round: the hole at the crop's top-left corner (1, 1) has
  // neighbours up (0, 1) = 1.5 m and left (1, 0) = 0.7 m outside the crop, right (1, 2) = 0.9 m,
  // down (2, 1) another hole; the diagonal (0, 0) = 1.9 m does not count.
  std::vector<std::uint16_t> counts(25, 1200);
  counts[0] = 1900;
  counts[1] = 1500;
  counts[5] = 700;
  counts[6] = 0;
  counts[7] = 900;
  counts[11] = 0;  // (2, 1): its neighbours are (1, 1) hole, (3, 1), (2, 0), (2, 2) = 1.2 m
  DepthSpec spec = SameSizeSpec(5, 5);
  spec.crop_top = spec.crop_bottom = spec.crop_left = spec.crop_right = 1;
  spec.output_width = spec.output_height = 3;
  DepthPreprocessor pre(spec);
  DepthFrameStats stats;
  const auto out = ProcessOne(pre, counts, &stats);
  EXPECT_NEAR(out[0], Mapped(spec, 1.5), kTol);
  EXPECT_NEAR(out[3], Mapped(spec, 1.2), kTol);
  EXPECT_EQ(stats.valid_pixels, 7);  // only the crop's 9 pixels count
  EXPECT_EQ(stats.roi_pixels, 9);
}

TEST(DepthPreprocessor, FarthestNeighbourDoesNotPropagateFilledValues) {
  // Row [0, 0, 1 m]: the first hole's only neighbour is a hole, so it reads far, not 1 m.
  DepthSpec spec = SameSizeSpec(3, 1);
  DepthPreprocessor pre(spec);
  const auto out = ProcessOne(pre, {0, 0, 1000});
  EXPECT_NEAR(out[0], 0.5f, kTol);
  EXPECT_NEAR(out[1], Mapped(spec, 1.0), kTol);
  EXPECT_NEAR(out[2], Mapped(spec, 1.0), kTol);
}

TEST(DepthPreprocessor, ClipsBeforeResampling) {
  // Area over [0.05 m, 3 m] with [0.1, 2] clip: the mean of the clipped values, not the clip of the mean.
  DepthSpec spec = SameSizeSpec(2, 1);
  spec.output_width = 1;
  spec.interpolation = DepthInterpolation::kArea;
  DepthPreprocessor pre(spec);
  EXPECT_NEAR(ProcessOne(pre, {50, 3000})[0], Mapped(spec, (0.1 + 2.0) / 2), kTol);
}

// --- resampling formulas (outputs in metres) -------------------------------------------------

std::vector<float> Resample(DepthInterpolation interpolation, const std::vector<std::uint16_t>& row_mm,
                            int out) {
  DepthPreprocessor pre(MetresSpec(static_cast<int>(row_mm.size()), 1, out, 1, interpolation));
  return ProcessOne(pre, row_mm);
}

TEST(DepthPreprocessorResample, NearestTakesThePixelUnderEachCentre) {
  // 4 -> 3: centres at (i + 0.5) * 4 / 3 = 0.67, 2, 3.33 -> pixels 0, 2, 3 (a centre on a boundary
  // takes the right-hand pixel).
  const auto out = Resample(DepthInterpolation::kNearest, {1000, 2000, 3000, 4000}, 3);
  EXPECT_NEAR(out[0], 1.0, kTol);
  EXPECT_NEAR(out[1], 3.0, kTol);
  EXPECT_NEAR(out[2], 4.0, kTol);
}

TEST(DepthPreprocessorResample, LinearInterpolatesBetweenCentresAndClampsAtEdges) {
  // 4 -> 2: x = 0.5, 2.5.  2 -> 3: x = -1/6 (clamped), 0.5, 7/6 (clamped).
  const auto down = Resample(DepthInterpolation::kLinear, {1000, 2000, 3000, 5000}, 2);
  EXPECT_NEAR(down[0], 1.5, kTol);
  EXPECT_NEAR(down[1], 4.0, kTol);
  const auto up = Resample(DepthInterpolation::kLinear, {1000, 4000}, 3);
  EXPECT_NEAR(up[0], 1.0, kTol);
  EXPECT_NEAR(up[1], 2.5, 2e-6);
  EXPECT_NEAR(up[2], 4.0, kTol);
}

TEST(DepthPreprocessorResample, AreaWeightsFractionalOverlaps) {
  // 3 -> 2: footprints [0, 1.5) and [1.5, 3).
  const auto down = Resample(DepthInterpolation::kArea, {1000, 2000, 4000}, 2);
  EXPECT_NEAR(down[0], (1.0 + 0.5 * 2.0) / 1.5, 2e-6);
  EXPECT_NEAR(down[1], (0.5 * 2.0 + 4.0) / 1.5, 2e-6);
  // 2 -> 3 (upscaling, same rule): [0, 2/3) in pixel 0, [2/3, 4/3) half each, [4/3, 2) in pixel 1.
  const auto up = Resample(DepthInterpolation::kArea, {1000, 4000}, 3);
  EXPECT_NEAR(up[0], 1.0, kTol);
  EXPECT_NEAR(up[1], 2.5, 2e-6);
  EXPECT_NEAR(up[2], 4.0, kTol);
}

TEST(DepthPreprocessorResample, AreaIsSeparableIn2D) {
  // 2 x 3 (rows x columns) -> 1 x 2: row weights 1/2 each, column weights as above.
  DepthPreprocessor pre(MetresSpec(3, 2, 2, 1, DepthInterpolation::kArea));
  const auto out = ProcessOne(pre, {1000, 2000, 4000, 3000, 2000, 6000});
  EXPECT_NEAR(out[0], ((1.0 + 3.0) / 2 + 0.5 * 2.0) / 1.5, 2e-6);
  EXPECT_NEAR(out[1], (0.5 * 2.0 + (4.0 + 6.0) / 2) / 1.5, 2e-6);
}

// --- smoothing, delay, reset -----------------------------------------------------------------

// A 2 x 2 frame of one depth; the spec maps metres to themselves.
std::vector<std::uint16_t> Uniform(std::uint16_t mm) { return std::vector<std::uint16_t>(4, mm); }

TEST(DepthPreprocessor, SmoothingIsAnExponentialAverageStartingFromTheFirstFrame) {
  DepthSpec spec = MetresSpec(2, 2, 2, 2, DepthInterpolation::kArea);
  spec.temporal_alpha = 0.25;
  DepthPreprocessor pre(spec);
  EXPECT_NEAR(ProcessOne(pre, Uniform(4000))[0], 4.0, kTol);
  EXPECT_NEAR(ProcessOne(pre, Uniform(8000))[0], 0.25 * 8 + 0.75 * 4, 2e-6);
  EXPECT_NEAR(ProcessOne(pre, Uniform(8000))[3], 0.25 * 8 + 0.75 * 5, 2e-6);
}

TEST(DepthPreprocessor, DelayShowsTheFrameFromDelayFramesAgoOrTheOldest) {
  DepthSpec spec = MetresSpec(2, 2, 2, 2, DepthInterpolation::kNearest);
  spec.delay_frames = 2;
  DepthPreprocessor pre(spec);
  const float expected[] = {1, 1, 1, 2, 3, 4};  // input k + 1 metres at frame k
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(ProcessOne(pre, Uniform(static_cast<std::uint16_t>(1000 * (k + 1))))[0], expected[k], kTol)
        << k;
}

TEST(DepthPreprocessor, DelayAppliesToTheSmoothedImages) {
  DepthSpec spec = MetresSpec(2, 2, 2, 2, DepthInterpolation::kLinear);
  spec.delay_frames = 1;
  spec.temporal_alpha = 0.5;
  DepthPreprocessor pre(spec);
  EXPECT_NEAR(ProcessOne(pre, Uniform(2000))[0], 2.0, kTol);  // smoothed 2
  EXPECT_NEAR(ProcessOne(pre, Uniform(4000))[0], 2.0, kTol);  // smoothed 3, shows 2
  EXPECT_NEAR(ProcessOne(pre, Uniform(4000))[0], 3.0, kTol);  // smoothed 3.5, shows 3
}

TEST(DepthPreprocessor, ResetForgetsSmoothingAndDelay) {
  DepthSpec spec = MetresSpec(2, 2, 2, 2, DepthInterpolation::kArea);
  spec.delay_frames = 3;
  spec.temporal_alpha = 0.5;
  DepthPreprocessor pre(spec);
  for (int k = 0; k < 5; ++k) ProcessOne(pre, Uniform(1000));
  pre.Reset();
  EXPECT_NEAR(ProcessOne(pre, Uniform(7000))[0], 7.0, kTol);
  EXPECT_NEAR(ProcessOne(pre, Uniform(9000))[0], 7.0, kTol);
}

TEST(DepthPreprocessor, RejectsWrongFramesWithoutTouchingOutputOrState) {
  DepthSpec spec = MetresSpec(2, 2, 2, 2, DepthInterpolation::kArea);
  spec.temporal_alpha = 0.5;
  DepthPreprocessor pre(spec);
  const auto frame = Uniform(3000);
  std::vector<float> out(4, -7.0f);
  EXPECT_EQ(pre.Process(frame.data(), 2, 3, kUnit, out.data()).status, DepthFrameStatus::kWrongSize);
  EXPECT_EQ(pre.Process(frame.data(), 2, 2, 0.0, out.data()).status, DepthFrameStatus::kInvalidDepthUnit);
  EXPECT_EQ(pre.Process(frame.data(), 2, 2, NAN, out.data()).status, DepthFrameStatus::kInvalidDepthUnit);
  EXPECT_EQ(out, std::vector<float>(4, -7.0f));
  EXPECT_NEAR(ProcessOne(pre, frame)[0], 3.0, kTol);  // still the first frame: not smoothed with anything
}

TEST(DepthPreprocessor, HonoursTheDepthUnit) {
  DepthPreprocessor pre(MetresSpec(2, 2, 2, 2, DepthInterpolation::kArea));
  std::vector<float> out(4);
  const auto frame = Uniform(4000);
  pre.Process(frame.data(), 2, 2, 0.00025, out.data());
  EXPECT_NEAR(out[0], 1.0, kTol);
}

TEST(DepthPreprocessor, ProcessAndResetDoNotAllocate) {
  ASSERT_TRUE(tools::AllocationCounter::Works());
  std::vector<std::uint16_t> frame(424 * 240);
  for (std::size_t i = 0; i < frame.size(); ++i)
    frame[i] = i % 11 == 0 ? 0 : static_cast<std::uint16_t>(300 + i % 3000);
  std::vector<float> out(58 * 87);
  for (const auto& [interpolation_name, interpolation] : kInterpolations) {
    for (const auto& [fill_name, fill] : kInvalidFills) {
      DepthSpec spec;
      spec.camera_width = 424;
      spec.camera_height = 240;
      spec.crop_bottom = 8;
      spec.crop_left = spec.crop_right = 16;
      spec.interpolation = interpolation;
      spec.invalid_fill = fill;
      spec.temporal_alpha = 0.5;
      spec.delay_frames = 2;
      DepthPreprocessor pre(spec);
      tools::AllocationCounter counter;
      for (int k = 0; k < 10; ++k) {
        ASSERT_EQ(pre.Process(frame.data(), 424, 240, kUnit, out.data()).status, DepthFrameStatus::kOk);
        if (k == 5) pre.Reset();
      }
      pre.Process(frame.data(), 640, 480, kUnit, out.data());
      EXPECT_EQ(counter.count(), 0);
    }
  }
}

}  // namespace
}  // namespace burrow::policy

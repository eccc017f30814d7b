#pragma once
// DepthSpec: how a policy expects its depth image — the `depth:` block of policy.yaml
// (docs/policy-bundles.md, docs/depth.md). The same spec drives the controller's preprocessing of
// real D435 frames and of burrow-sim's simulated ones, so both reach the network identically.

#include <utility>

namespace burrow::policy {

// How the cropped image is resampled to the policy's size (docs/depth.md gives the formulas).
enum class DepthInterpolation {
  kNearest,  // the source pixel under each output pixel's centre
  kLinear,   // bilinear on pixel centres, edges clamped (OpenCV INTER_LINEAR)
  kArea,     // mean over each output pixel's footprint, fractional overlaps weighted (OpenCV INTER_AREA)
};

// What replaces a pixel the camera reported as 0 ("no depth") before resampling.
enum class InvalidFill {
  kFarClip,            // far_m: a hole reads as open space
  kNearClip,           // near_m: a hole reads as an obstacle at the lens
  kFarthestNeighbour,  // the farthest valid of the 4-neighbours in the input frame, else far_m
};

// Every value with its policy.yaml name (`interpolation:`, `invalid_fill:`).
inline constexpr std::pair<const char*, DepthInterpolation> kInterpolations[] = {
    {"nearest", DepthInterpolation::kNearest},
    {"linear", DepthInterpolation::kLinear},
    {"area", DepthInterpolation::kArea}};
inline constexpr std::pair<const char*, InvalidFill> kInvalidFills[] = {
    {"far_clip", InvalidFill::kFarClip},
    {"near_clip", InvalidFill::kNearClip},
    {"farthest_neighbour", InvalidFill::kFarthestNeighbour}};

struct DepthSpec {
  // The camera the policy was trained with; frames of another size are refused at start, and
  // intrinsics that differ by more than the tolerance are refused with the reason.
  int camera_width = 0;             // px
  int camera_height = 0;            // px
  double horizontal_fov_deg = 0.0;  // 0: not checked
  double fov_tolerance_deg = 3.0;

  // Region of interest: pixels removed from each edge of the camera image.
  int crop_top = 0;
  int crop_bottom = 0;
  int crop_left = 0;
  int crop_right = 0;

  int output_height = 58;  // rows fed to the network
  int output_width = 87;   // columns
  DepthInterpolation interpolation = DepthInterpolation::kArea;
  InvalidFill invalid_fill = InvalidFill::kFarthestNeighbour;

  // Metres are clipped to [near_m, far_m], then mapped linearly: near_m -> output_min,
  // far_m -> output_max (the seed paper: [0, 2] m -> [-0.5, 0.5]).
  double near_m = 0.0;
  double far_m = 2.0;
  double output_min = -0.5;
  double output_max = 0.5;

  // Exponential smoothing over frames: y = alpha * x + (1 - alpha) * y_prev; 1 disables it.
  double temporal_alpha = 1.0;
  // The network sees the frame this many camera frames before the newest (0: the newest), as
  // in training (the seed's student sees the previous frame).
  int delay_frames = 0;
};

}  // namespace burrow::policy

#pragma once
// DepthPreprocessor: turns one raw depth frame (uint16 counts, as a D435's Z16 stream or
// burrow-sim's camera deliver it) into the image a policy's depth encoder expects, as its
// DepthSpec says. The same code runs on real and simulated frames; tools/depth_reference.py is an
// independent numpy implementation of the same semantics that the golden tests compare against
// (docs/depth.md).
//
// Per frame, in this order:
//   1. metres:   d = count * depth_unit_m; count 0 is "no depth" (invalid)
//   2. fill:     every invalid pixel of the region of interest gets the InvalidFill value —
//                far_m, near_m, or the farthest of its valid 4-neighbours (up, down, left, right;
//                looked up in the whole input frame before any filling, so the result does not
//                depend on scan order), far_m when none is valid
//   3. crop:     keep rows [crop_top, H - crop_bottom) and columns [crop_left, W - crop_right)
//   4. clip:     d = min(max(d, near_m), far_m)
//   5. resample: the crop (h x w) to output_height x output_width, separably in rows and columns.
//                Per axis, with s = in / out and output index i:
//                  nearest: source floor((i + 0.5) * s)  (PyTorch nearest-exact and OpenCV
//                           INTER_NEAREST_EXACT but for centres exactly on a pixel boundary)
//                  linear:  x = (i + 0.5) * s - 0.5, x0 = floor(x), t = x - x0;
//                           (1 - t) * v[clamp(x0)] + t * v[clamp(x0 + 1)], clamp to [0, in - 1]
//                           (OpenCV INTER_LINEAR)
//                  area:    the mean of v over the footprint [i * s, (i + 1) * s), source pixel k
//                           covering [k, k + 1) and weighted by its overlap (OpenCV INTER_AREA
//                           when both axes shrink or both grow; when one axis shrinks and the
//                           other grows OpenCV switches to a linear-like rule, this stays area)
//   6. map:      y = output_min + (d - near_m) * (output_max - output_min) / (far_m - near_m)
//   7. smooth:   y_s = temporal_alpha * y + (1 - temporal_alpha) * y_s_previous; the first frame
//                after construction or Reset() is taken as is
//   8. delay:    the output is the smoothed image of delay_frames frames before this one; until
//                that many frames exist, the oldest one since Reset()
//
// Memory model: the constructor validates the spec and allocates everything (the resampling
// tables, one crop row, the row-resampled image, the smoothing state and the delay ring of
// delay_frames + 1 images). Process() and Reset() then allocate nothing, take no locks and do no
// I/O. One thread uses one DepthPreprocessor.
//
// Cost: each crop row some output row reads is converted once (fill, clip, map; 8 pixels per
// vector step) and added to the output rows it feeds; the other crop rows are only counted for
// the valid fraction; a column pass over the tap table finishes. See docs/depth.md for numbers.

#include <cstdint>
#include <string>
#include <vector>

#include "policy/depth_spec.h"

namespace burrow::policy {

enum class DepthFrameStatus {
  kOk,
  kWrongSize,         // the frame is not camera_width x camera_height; nothing was computed
  kInvalidDepthUnit,  // depth_unit_m is not a finite positive number; nothing was computed
};

const char* ToString(DepthFrameStatus status);

// What Process() saw in the frame's region of interest.
struct DepthFrameStats {
  DepthFrameStatus status = DepthFrameStatus::kOk;
  int valid_pixels = 0;         // non-zero counts in the region of interest
  int roi_pixels = 0;           // pixels in the region of interest
  double valid_fraction = 0.0;  // valid_pixels / roi_pixels; 0 is an all-invalid frame
};

class DepthPreprocessor {
 public:
  // Validates every field of `spec` and allocates. Throws std::invalid_argument naming the field
  // and its value (a crop that leaves nothing of the camera image, far_m <= near_m,
  // temporal_alpha outside (0, 1], a negative delay, ...). Not real-time.
  explicit DepthPreprocessor(const DepthSpec& spec);
  DepthPreprocessor(const DepthPreprocessor&) = delete;
  DepthPreprocessor& operator=(const DepthPreprocessor&) = delete;

  // Empty if a camera of this size and focal length is the one the policy expects; otherwise the
  // reason: another size, or a horizontal field of view 2 * atan(width / (2 * fx)) more than
  // fov_tolerance_deg away from horizontal_fov_deg (checked only when that is set). Start-up only.
  std::string CheckCamera(int width, int height, double fx) const;

  // Preprocesses one frame: `counts` is height x width row-major, `depth_unit_m` metres per count;
  // writes output_height x output_width floats row-major to `output`. On a status other than kOk
  // `output` and the smoothing and delay state are untouched. Real-time safe.
  DepthFrameStats Process(const std::uint16_t* counts, int width, int height, double depth_unit_m,
                          float* output) noexcept;

  // Forgets the smoothing state and the delayed frames; the next frame starts afresh. Real-time safe.
  void Reset() noexcept { frames_since_reset_ = 0; }

  const DepthSpec& spec() const { return spec_; }
  int output_size() const { return spec_.output_height * spec_.output_width; }

  // One axis of the resampling: output i = sum of weight[t] * source[index[t]] over t in
  // [begin[i], begin[i + 1]).
  struct AxisTaps {
    std::vector<int> begin;  // output size + 1 offsets
    std::vector<int> index;  // source index per tap
    std::vector<float> weight;
  };

 private:
  struct CountMap;
  // Converts crop row `roi_row` to output values (filled, clipped, mapped) in `out`; returns its
  // number of valid pixels.
  int ConvertRow(const std::uint16_t* counts, int width, int height, int roi_row, CountMap map,
                 float* out) const;

  const DepthSpec spec_;
  const int roi_height_;
  const int roi_width_;
  AxisTaps row_uses_;  // per crop row: the output rows it adds to, with their weights
  AxisTaps columns_;   // per output column: the crop columns it reads (in block order), with weights
  const int stride_;   // floats per row of row_ and vertical_: roi_width_ rounded up to the block
  std::vector<std::uint16_t> zero_row_;  // roi_width_ holes: the neighbours beyond the frame's edge rows
  // One crop row, clipped and already mapped to the output range (mapping and resampling commute:
  // every resampled value is a weighted mean), columns in block order (see the .cc).
  std::vector<float> row_;
  std::vector<float> vertical_;  // output_height x stride_, after the row pass
  std::vector<float> smoothed_;  // output_height x output_width
  std::vector<float> ring_;      // (delay_frames + 1) x output_height x output_width
  long long frames_since_reset_ = 0;
};

}  // namespace burrow::policy

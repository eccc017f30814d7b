#include "policy/depth_preprocessor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::policy {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBlock = 8;  // counts per 16-byte vector

[[noreturn]] void Invalid(const std::string& field, const std::string& why) {
  throw std::invalid_argument("depth spec: " + field + " " + why);
}

template <typename T>
std::string Str(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void Validate(const DepthSpec& s) {
  if (s.camera_width <= 0) Invalid("camera_width", "must be positive, got " + Str(s.camera_width));
  if (s.camera_height <= 0) Invalid("camera_height", "must be positive, got " + Str(s.camera_height));
  if (!(s.horizontal_fov_deg == 0.0 || (s.horizontal_fov_deg > 0.0 && s.horizontal_fov_deg < 180.0)))
    Invalid("horizontal_fov_deg", "must be 0 (unchecked) or in (0, 180), got " + Str(s.horizontal_fov_deg));
  if (!(s.fov_tolerance_deg >= 0.0 && std::isfinite(s.fov_tolerance_deg)))
    Invalid("fov_tolerance_deg", "must be finite and >= 0, got " + Str(s.fov_tolerance_deg));
  const std::pair<const char*, int> crops[] = {{"crop_top", s.crop_top},
                                               {"crop_bottom", s.crop_bottom},
                                               {"crop_left", s.crop_left},
                                               {"crop_right", s.crop_right}};
  for (const auto& [name, value] : crops)
    if (value < 0) Invalid(name, "must be >= 0, got " + Str(value));
  if (s.crop_top + s.crop_bottom >= s.camera_height)
    Invalid("crop_top + crop_bottom", "(" + Str(s.crop_top) + " + " + Str(s.crop_bottom) +
                                          ") leaves no rows of the " + Str(s.camera_height) +
                                          "-row camera image");
  if (s.crop_left + s.crop_right >= s.camera_width)
    Invalid("crop_left + crop_right", "(" + Str(s.crop_left) + " + " + Str(s.crop_right) +
                                          ") leaves no columns of the " + Str(s.camera_width) +
                                          "-column camera image");
  if (s.output_height <= 0) Invalid("output_height", "must be positive, got " + Str(s.output_height));
  if (s.output_width <= 0) Invalid("output_width", "must be positive, got " + Str(s.output_width));
  if (!(s.near_m >= 0.0 && std::isfinite(s.near_m)))
    Invalid("near_m", "must be finite and >= 0, got " + Str(s.near_m));
  if (!(s.far_m > s.near_m && std::isfinite(s.far_m)))
    Invalid("far_m", "must be finite and greater than near_m (" + Str(s.near_m) + "), got " + Str(s.far_m));
  if (!std::isfinite(s.output_min)) Invalid("output_min", "must be finite, got " + Str(s.output_min));
  if (!std::isfinite(s.output_max)) Invalid("output_max", "must be finite, got " + Str(s.output_max));
  if (s.output_min == s.output_max)
    Invalid("output_max", "must differ from output_min, both are " + Str(s.output_min));
  if (!(s.temporal_alpha > 0.0 && s.temporal_alpha <= 1.0))
    Invalid("temporal_alpha", "must be in (0, 1], got " + Str(s.temporal_alpha));
  if (s.delay_frames < 0) Invalid("delay_frames", "must be >= 0, got " + Str(s.delay_frames));
  if (s.invalid_fill != InvalidFill::kFarClip && s.invalid_fill != InvalidFill::kNearClip &&
      s.invalid_fill != InvalidFill::kFarthestNeighbour)
    Invalid("invalid_fill", "has an unknown value " + Str(static_cast<int>(s.invalid_fill)));
}

using AxisTaps = DepthPreprocessor::AxisTaps;

void AddTap(AxisTaps* taps, int index, double weight) {
  if (weight == 0.0) return;  // e.g. a linear output exactly on a source centre
  taps->index.push_back(index);
  taps->weight.push_back(static_cast<float>(weight));
}

// Output i reads source floor((i + 0.5) * in / out), in integers: floor((2i + 1) * in / (2 out)).
AxisTaps NearestTaps(int in, int out) {
  AxisTaps taps;
  for (int i = 0; i < out; ++i) {
    taps.begin.push_back(static_cast<int>(taps.index.size()));
    const long long source = (2LL * i + 1) * in / (2LL * out);
    AddTap(&taps, static_cast<int>(std::min<long long>(source, in - 1)), 1.0);
  }
  taps.begin.push_back(static_cast<int>(taps.index.size()));
  return taps;
}

// Pixel centres: output i sits at source (i + 0.5) * in / out - 0.5, between two clamped neighbours.
AxisTaps LinearTaps(int in, int out) {
  AxisTaps taps;
  for (int i = 0; i < out; ++i) {
    taps.begin.push_back(static_cast<int>(taps.index.size()));
    const double x = (i + 0.5) * in / out - 0.5;
    const double x0 = std::floor(x);
    const double t = x - x0;
    const int k = static_cast<int>(x0);
    AddTap(&taps, std::clamp(k, 0, in - 1), 1.0 - t);
    AddTap(&taps, std::clamp(k + 1, 0, in - 1), t);
  }
  taps.begin.push_back(static_cast<int>(taps.index.size()));
  return taps;
}

// Output i averages the footprint [i * in / out, (i + 1) * in / out). Scaled by `out`, the
// footprint is [i * in, (i + 1) * in) and source pixel k is [k * out, (k + 1) * out), so the
// overlaps are exact integers and each weight is overlap / in.
AxisTaps AreaTaps(int in, int out) {
  AxisTaps taps;
  for (int i = 0; i < out; ++i) {
    taps.begin.push_back(static_cast<int>(taps.index.size()));
    const long long lo = static_cast<long long>(i) * in, hi = lo + in;
    for (long long k = lo / out; k * out < hi; ++k) {
      const long long overlap = std::min((k + 1) * out, hi) - std::max(k * out, lo);
      if (overlap > 0) AddTap(&taps, static_cast<int>(k), static_cast<double>(overlap) / in);
    }
  }
  taps.begin.push_back(static_cast<int>(taps.index.size()));
  return taps;
}

AxisTaps MakeTaps(DepthInterpolation interpolation, int in, int out) {
  switch (interpolation) {
    case DepthInterpolation::kNearest:
      return NearestTaps(in, out);
    case DepthInterpolation::kLinear:
      return LinearTaps(in, out);
    case DepthInterpolation::kArea:
      return AreaTaps(in, out);
  }
  throw std::invalid_argument("depth spec: interpolation has an unknown value " +
                              Str(static_cast<int>(interpolation)));
}

// The same weights seen from the source: for each source index, the outputs it adds to.
AxisTaps Transpose(const AxisTaps& taps, int in) {
  AxisTaps uses;
  const int out = static_cast<int>(taps.begin.size()) - 1;
  for (int k = 0; k < in; ++k) {
    uses.begin.push_back(static_cast<int>(uses.index.size()));
    for (int i = 0; i < out; ++i)
      for (int t = taps.begin[i]; t < taps.begin[i + 1]; ++t)
        if (taps.index[t] == k) AddTap(&uses, i, taps.weight[t]);
  }
  uses.begin.push_back(static_cast<int>(uses.index.size()));
  return uses;
}

// GCC/Clang vector extensions (SSE2 on x86-64, NEON on aarch64, no intrinsics) with the same
// arithmetic as the scalar code beside them: blocks of 8 counts, as two halves of 4 floats.
using Counts8 = std::uint16_t __attribute__((vector_size(16)));
using Mask8 = std::int16_t __attribute__((vector_size(16)));  // -1 where a comparison holds
using Words4 = std::uint32_t __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));
using Float4 = float __attribute__((vector_size(16)));
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "Words4 splits Counts8 into even and odd lanes");

Counts8 LoadCounts(const std::uint16_t* p) {
  Counts8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
Float4 LoadFloats(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
void StoreFloats(float* p, Float4 v) { std::memcpy(p, &v, sizeof v); }
Counts8 Max(Counts8 a, Counts8 b) { return a > b ? a : b; }
int Sum(Mask8 v) {
  int sum = 0;
  for (int i = 0; i < kBlock; ++i) sum += v[i];
  return sum;
}

// Where column c of a crop row is kept in the float rows: within each block of 8 the even columns
// come first, then the odd ones — the order in which a block of counts widens to two float halves
// without a shuffle. Only the column pass reads columns, through its taps, which use this order.
int BlockSlot(int c) { return c / kBlock * kBlock + (c % 2) * (kBlock / 2) + (c % kBlock) / 2; }

int CountValid(const std::uint16_t* row, int n) {
  Mask8 invalid{};  // per lane: minus the number of non-zero counts
  int c = 0;
  for (; c + kBlock <= n; c += kBlock) invalid += LoadCounts(row + c) != 0;
  int valid = -Sum(invalid);
  for (; c < n; ++c) valid += row[c] != 0;
  return valid;
}

}  // namespace

// A count's output value: a hole (count 0) becomes `hole`, then clamp to [lo, hi] = [near, far] /
// unit, then scale and offset map it to the output range.
struct DepthPreprocessor::CountMap {
  float lo, hi, scale, offset;

  float Apply(std::uint16_t count, float hole) const {
    const float c = count != 0 ? static_cast<float>(count) : hole;
    return std::min(std::max(c, lo), hi) * scale + offset;
  }
  Float4 Apply(Int4 count, float hole) const {
    Float4 c = __builtin_convertvector(count, Float4);
    c = count != 0 ? c : Float4{} + hole;
    c = c < lo ? Float4{} + lo : c;
    c = c > hi ? Float4{} + hi : c;
    return c * scale + offset;
  }
  // Eight counts to out[0, 8) in BlockSlot order.
  void ApplyBlock(Counts8 counts, float hole, float* out) const {
    const Words4 words = reinterpret_cast<Words4>(counts);
    StoreFloats(out, Apply(reinterpret_cast<Int4>(words & 0xFFFFu), hole));
    StoreFloats(out + kBlock / 2, Apply(reinterpret_cast<Int4>(words >> 16), hole));
  }
};

const char* ToString(DepthFrameStatus status) {
  switch (status) {
    case DepthFrameStatus::kOk:
      return "ok";
    case DepthFrameStatus::kWrongSize:
      return "frame size differs from the policy's camera";
    case DepthFrameStatus::kInvalidDepthUnit:
      return "depth unit is not a finite positive number";
  }
  return "unknown";
}

DepthPreprocessor::DepthPreprocessor(const DepthSpec& spec)
    : spec_((Validate(spec), spec)),
      roi_height_(spec.camera_height - spec.crop_top - spec.crop_bottom),
      roi_width_(spec.camera_width - spec.crop_left - spec.crop_right),
      row_uses_(Transpose(MakeTaps(spec.interpolation, roi_height_, spec.output_height), roi_height_)),
      columns_(MakeTaps(spec.interpolation, roi_width_, spec.output_width)),
      stride_((roi_width_ + kBlock - 1) / kBlock * kBlock),
      zero_row_(roi_width_, 0),
      row_(stride_, 0.0f),
      vertical_(static_cast<std::size_t>(spec.output_height) * stride_),
      smoothed_(output_size()),
      ring_(static_cast<std::size_t>(spec.delay_frames + 1) * output_size()) {
  for (int& k : columns_.index) k = BlockSlot(k);
}

std::string DepthPreprocessor::CheckCamera(int width, int height, double fx) const {
  if (width != spec_.camera_width || height != spec_.camera_height)
    return "the camera delivers " + Str(width) + "x" + Str(height) + " frames, the policy expects " +
           Str(spec_.camera_width) + "x" + Str(spec_.camera_height);
  if (spec_.horizontal_fov_deg == 0.0) return "";
  if (!(fx > 0.0 && std::isfinite(fx)))
    return "the camera's focal length fx = " + Str(fx) + " px is not positive";
  const double fov_deg = 2.0 * std::atan(width / (2.0 * fx)) * 180.0 / kPi;
  if (std::abs(fov_deg - spec_.horizontal_fov_deg) > spec_.fov_tolerance_deg)
    return "the camera's horizontal field of view is " + Str(fov_deg) + " deg (fx = " + Str(fx) + " px at " +
           Str(width) + " px), the policy was trained with " + Str(spec_.horizontal_fov_deg) + " +- " +
           Str(spec_.fov_tolerance_deg) + " deg";
  return "";
}

int DepthPreprocessor::ConvertRow(const std::uint16_t* counts, int width, int height, int roi_row,
                                  const CountMap map, float* out) const {
  const int y = spec_.crop_top + roi_row;
  const std::uint16_t* row = counts + static_cast<std::ptrdiff_t>(y) * width + spec_.crop_left;
  const bool neighbours = spec_.invalid_fill == InvalidFill::kFarthestNeighbour;
  const float hole = spec_.invalid_fill == InvalidFill::kNearClip ? map.lo : map.hi;
  // Neighbours come from the unfilled frame, including pixels outside the crop; beyond the
  // frame's top and bottom rows they read as holes (zero_row_).
  const std::uint16_t* above = y > 0 ? row - width : zero_row_.data();
  const std::uint16_t* below = y + 1 < height ? row + width : zero_row_.data();
  int valid = 0;
  const auto scalar = [&](int c) {
    std::uint16_t filled = row[c];
    valid += filled != 0;
    if (filled == 0 && neighbours) {
      const int x = spec_.crop_left + c;
      filled = std::max(above[c], below[c]);
      if (x > 0) filled = std::max(filled, row[c - 1]);
      if (x + 1 < width) filled = std::max(filled, row[c + 1]);
    }
    out[BlockSlot(c)] = map.Apply(filled, hole);
  };

  Mask8 invalid{};  // per lane: minus the number of non-zero counts
  for (int c = 0; c < roi_width_; c += kBlock) {
    // A block goes as a vector when it is whole and, for the neighbour rule, its left and right
    // neighbours are inside the frame.
    const bool whole = c + kBlock <= roi_width_;
    const bool has_sides =
        (c > 0 || spec_.crop_left > 0) && (c + kBlock < roi_width_ || spec_.crop_right > 0);
    if (!whole || (neighbours && !has_sides)) {
      for (int k = c; k < std::min(c + kBlock, roi_width_); ++k) scalar(k);
      continue;
    }
    const Counts8 count = LoadCounts(row + c);
    const Mask8 is_valid = count != 0;
    invalid += is_valid;
    Counts8 filled = count;
    if (neighbours) {
      filled = is_valid ? count
                        : Max(Max(LoadCounts(above + c), LoadCounts(below + c)),
                              Max(LoadCounts(row + c - 1), LoadCounts(row + c + 1)));
    }
    map.ApplyBlock(filled, hole, out + c);
  }
  return valid - Sum(invalid);
}

DepthFrameStats DepthPreprocessor::Process(const std::uint16_t* counts, int width, int height,
                                           double depth_unit_m, float* output) noexcept {
  DepthFrameStats stats;
  stats.roi_pixels = roi_height_ * roi_width_;
  if (width != spec_.camera_width || height != spec_.camera_height) {
    stats.status = DepthFrameStatus::kWrongSize;
    return stats;
  }
  if (!(depth_unit_m > 0.0 && std::isfinite(depth_unit_m))) {
    stats.status = DepthFrameStatus::kInvalidDepthUnit;
    return stats;
  }
  // Clipping d = count * unit to [near, far] is clipping count to [near, far] / unit.
  const double per_metre = (spec_.output_max - spec_.output_min) / (spec_.far_m - spec_.near_m);
  const CountMap map{static_cast<float>(spec_.near_m / depth_unit_m),
                     static_cast<float>(spec_.far_m / depth_unit_m),
                     static_cast<float>(depth_unit_m * per_metre),
                     static_cast<float>(spec_.output_min - spec_.near_m * per_metre)};

  // Row pass: each crop row that some output row reads is converted once and added, weighted, to
  // those output rows (stride_ is a multiple of the block; the padding slots stay 0).
  std::fill(vertical_.begin(), vertical_.end(), 0.0f);
  for (int r = 0; r < roi_height_; ++r) {
    if (row_uses_.begin[r] == row_uses_.begin[r + 1]) {
      stats.valid_pixels += CountValid(
          counts + static_cast<std::ptrdiff_t>(spec_.crop_top + r) * width + spec_.crop_left, roi_width_);
      continue;
    }
    stats.valid_pixels += ConvertRow(counts, width, height, r, map, row_.data());
    // Locals, so that the stores through v cannot be taken to change them.
    const float* row = row_.data();
    const int stride = stride_;
    for (int t = row_uses_.begin[r]; t < row_uses_.begin[r + 1]; ++t) {
      float* v = &vertical_[static_cast<std::size_t>(row_uses_.index[t]) * stride];
      const Float4 weight = Float4{} + row_uses_.weight[t];
      for (int c = 0; c < stride; c += kBlock / 2)
        StoreFloats(v + c, LoadFloats(v + c) + weight * LoadFloats(row + c));
    }
  }
  stats.valid_fraction = static_cast<double>(stats.valid_pixels) / stats.roi_pixels;

  // Column pass, fused with the temporal smoothing.
  const bool first = frames_since_reset_ == 0;
  const float alpha = static_cast<float>(spec_.temporal_alpha);
  for (int i = 0; i < spec_.output_height; ++i) {
    const float* v = &vertical_[static_cast<std::size_t>(i) * stride_];
    float* s = &smoothed_[static_cast<std::size_t>(i) * spec_.output_width];
    for (int j = 0; j < spec_.output_width; ++j) {
      float y = 0.0f;
      for (int t = columns_.begin[j]; t < columns_.begin[j + 1]; ++t)
        y += columns_.weight[t] * v[columns_.index[t]];
      s[j] = first ? y : alpha * y + (1.0f - alpha) * s[j];
    }
  }

  // Delay ring: frame k (since reset) lives in slot k mod (delay + 1); the output is frame
  // max(k - delay, 0).
  const int slots = spec_.delay_frames + 1;
  const std::size_t n = smoothed_.size();
  const long long k = frames_since_reset_;
  std::memcpy(&ring_[static_cast<std::size_t>(k % slots) * n], smoothed_.data(), n * sizeof(float));
  const long long shown = std::max(k - spec_.delay_frames, 0LL);
  std::memcpy(output, &ring_[static_cast<std::size_t>(shown % slots) * n], n * sizeof(float));
  ++frames_since_reset_;
  return stats;
}

}  // namespace burrow::policy

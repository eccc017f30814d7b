#include "policy/engine/internal/kernels.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Core>

#include "policy/engine/internal/vector_kernels.h"

namespace burrow::policy::engine::internal {
namespace {

// x86-64 CPUs with AVX-512 run the AVX-512 compilation of the vector kernels (vector_kernels.h).
#if defined(__x86_64__)
const bool kAvx512 = kVectorKernels && CpuHasAvx512();
#endif

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;
using ConstRowView = Eigen::Map<const RowMatrix, Eigen::Unaligned, Stride>;
using RowView = Eigen::Map<RowMatrix, Eigen::Unaligned, Stride>;
using ArrayView = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayView = Eigen::Map<const Eigen::ArrayXf>;

// Eigen's GEMM packs blocks of both operands into temporaries that live on the stack only below
// EIGEN_STACK_ALLOCATION_LIMIT (128 KiB); bigger ones go to the heap. Splitting the product into
// tiles whose packed blocks (tile x k floats) stay under 96 KiB means no run allocates.
int64_t TileSize(int64_t k) {
  return std::max<int64_t>(8, std::min<int64_t>(256, 24 * 1024 / std::max<int64_t>(k, 1)));
}

// C[m,n] = A[m,k] * B[k,n], all row-major with leading dimensions lda, (b's own) and ldc.
void TiledProduct(const float* a, int64_t lda, const ConstRowView& b, float* c, int64_t ldc, int64_t m,
                  int64_t k, int64_t n) {
  const int64_t tile = TileSize(k);
  for (int64_t i0 = 0; i0 < m; i0 += tile) {
    const int64_t mi = std::min(tile, m - i0);
    ConstRowView a_tile(a + i0 * lda, mi, k, Stride(lda));
    for (int64_t j0 = 0; j0 < n; j0 += tile) {
      const int64_t nj = std::min(tile, n - j0);
      RowView c_tile(c + i0 * ldc + j0, mi, nj, Stride(ldc));
      c_tile.noalias() = a_tile * b.middleCols(j0, nj);
    }
  }
}

using Panel = Eigen::Matrix<float, kPanelRows, 1>;
using ConstPanelView = Eigen::Map<const Panel>;

// The accumulators of one group of kGroup panels (kGroup*kPanelRows outputs) of y = W x, named
// (not an array) so that they stay in registers.
template <int kGroup>
struct PanelAccumulators {
  static_assert(kGroup >= 1 && kGroup <= 4, "one to four panels");
  Panel acc0 = Panel::Zero(), acc1 = Panel::Zero(), acc2 = Panel::Zero(), acc3 = Panel::Zero();

  // Adds one column of the group's weights times x[q].
  void Add(const float* column, float xq) {
    acc0.noalias() += ConstPanelView(column) * xq;
    if (kGroup > 1) acc1.noalias() += ConstPanelView(column + kPanelRows) * xq;
    if (kGroup > 2) acc2.noalias() += ConstPanelView(column + 2 * kPanelRows) * xq;
    if (kGroup > 3) acc3.noalias() += ConstPanelView(column + 3 * kPanelRows) * xq;
  }
  void Store(float* y, int64_t rows) const {
    const Panel* acc[4] = {&acc0, &acc1, &acc2, &acc3};
    for (int g = 0; g < kGroup; ++g) {
      const int64_t n = std::min<int64_t>(kPanelRows, rows - g * kPanelRows);
      if (n > 0) std::copy(acc[g]->data(), acc[g]->data() + n, y + g * kPanelRows);
    }
  }
};

// One group of y = W x: per column one broadcast of x[q] and kGroup independent FMAs over
// contiguous weights, so the whole group is one sequential stream. A wide layer (62400 x 128 in
// the depth encoder, 32 MB read once per run) then runs at memory bandwidth, and each x load is
// shared by the group.
template <int kGroup>
void PanelGroupGemv(const float* w, int64_t k, const float* x, float* y, int64_t rows) {
  PanelAccumulators<kGroup> acc;
  for (int64_t q = 0; q < k; ++q) acc.Add(w + q * kGroup * kPanelRows, x[q]);
  acc.Store(y, rows);
}

// The same for bf16 pairs: each word column decoded into its two float columns first.
template <int kGroup>
void PanelGroupGemv(const uint32_t* w, int64_t k, const float* x, float* y, int64_t rows) {
  constexpr int64_t kRows = kGroup * kPanelRows;
  PanelAccumulators<kGroup> acc;
  float upper[kRows], lower[kRows];
  for (int64_t q = 0; q < k; q += 2) {
    const uint32_t* words = w + q / 2 * kRows;
    for (int64_t r = 0; r < kRows; ++r) {
      upper[r] = Bf16ToFloat(static_cast<uint16_t>(words[r] >> 16));
      lower[r] = Bf16ToFloat(static_cast<uint16_t>(words[r] & 0xFFFFu));
    }
    acc.Add(upper, x[q]);
    if (q + 1 < k) acc.Add(lower, x[q + 1]);
  }
  acc.Store(y, rows);
}

// Weight elements per packed row: a float per column, or a bf16 pair per two columns.
int64_t PackedColumns(const float*, int64_t k) { return k; }
int64_t PackedColumns(const uint32_t*, int64_t k) { return (k + 1) / 2; }

// y[n] = W x for W packed by PackPanels or PackPanelsBf16, on Eigen's fixed-size packets.
template <typename Weight>
void PanelGemv(const Weight* w, int64_t n, int64_t k, const float* x, float* y) {
  const int64_t columns = PackedColumns(w, k);
  ForEachPanelGroup(n, [&](auto panels, int64_t row, int64_t rows) {
    PanelGroupGemv<decltype(panels)::value>(w + row * columns, k, x, y + row, rows);
  });
}

template <typename Weight>
void PortablePanelGemv(const Weight* w, int64_t n, int64_t k, const float* x, const float* bias,
                       const float* addend, const Activation& act, float* y) {
  PanelGemv(w, n, k, x, y);
  if (bias != nullptr) ArrayView(y, n) += ConstArrayView(bias, n);
  if (addend != nullptr) ArrayView(y, n) += ConstArrayView(addend, n);
  PortableActivation(act, y, n);
}

// Packs a row-major n x k matrix of any element type into panel groups (kernels.h).
template <typename T>
std::vector<T> PackPanelGroups(const T* w, int64_t n, int64_t k) {
  std::vector<T> packed(static_cast<size_t>(PackedFloats(n, k)), T{0});
  const int64_t panels = (n + kPanelRows - 1) / kPanelRows;
  for (int64_t r = 0; r < n; ++r) {
    const int64_t panel = r / kPanelRows;
    const int64_t group_start = panel / kPanelGroup * kPanelGroup;
    const int64_t group_size = std::min(kPanelGroup, panels - group_start);
    T* group = packed.data() + group_start * kPanelRows * k;
    const int64_t lane = (panel - group_start) * kPanelRows + r % kPanelRows;
    for (int64_t q = 0; q < k; ++q) group[q * group_size * kPanelRows + lane] = w[r * k + q];
  }
  return packed;
}

template <typename Weight>
using GemvKernel = void (*)(const Weight*, int64_t, int64_t, const float*, const float*, const float*,
                            const Activation&, float*);

// The GEMV of the widest vector compilation this CPU runs, else the portable one (chosen once).
template <typename Weight>
GemvKernel<Weight> PickGemv(GemvKernel<Weight> avx512_kernel, GemvKernel<Weight> vector_kernel,
                            GemvKernel<Weight> portable_kernel) {
#if defined(__x86_64__)
  if (kAvx512) return avx512_kernel;
#else
  (void)avx512_kernel;
#endif
  return kVectorKernels ? vector_kernel : portable_kernel;
}

#if defined(__x86_64__)
const GemvKernel<float> kGemv = PickGemv<float>(&avx512::VectorGemv, &VectorGemv, &PortableGemv);
const GemvKernel<uint32_t> kGemvBf16 =
    PickGemv<uint32_t>(&avx512::VectorGemvBf16, &VectorGemvBf16, &PortableGemvBf16);
#else
const GemvKernel<float> kGemv = PickGemv<float>(nullptr, &VectorGemv, &PortableGemv);
const GemvKernel<uint32_t> kGemvBf16 = PickGemv<uint32_t>(nullptr, &VectorGemvBf16, &PortableGemvBf16);
#endif

using Int8Products = void (*)(const uint32_t*, int64_t, int64_t, const int8_t*, float*);
using Int8Quantize = float (*)(const float*, int64_t, int8_t*);

// The int8 products of the fastest kernel this CPU runs: VNNI, else the widest vector
// compilation, else the portable one (chosen once). All give the same integers.
Int8Products PickInt8Products() {
#if defined(__x86_64__)
  if (kVectorKernels && CpuHasAvx512Vnni()) return &avx512vnni::Int8Products;
  if (kAvx512) return &avx512::VectorInt8Products;
#endif
  return kVectorKernels ? &VectorInt8Products : &PortableInt8Products;
}

const Int8Products kInt8Products = PickInt8Products();

// Quantises x into scratch, has `products` write the sums to y, then y = act(s_r s_x y + bias +
// addend) (kernels.h, PackPanelsInt8): the float32 part of an int8 GEMV, the same code whichever
// kernels ran.
void Int8Gemv(Int8Quantize quantize, Int8Products products, const uint32_t* w, int64_t n, int64_t k,
              const float* x, const float* bias, const float* addend, const Activation& act, float* y,
              float* scratch) {
  int8_t* xq = reinterpret_cast<int8_t*>(scratch);
  const float x_scale = quantize(x, k, xq);
  products(w, n, k, xq, y);
  const ConstArrayView row_scales(reinterpret_cast<const float*>(w + PackedQuads(n, k)), n);
  ArrayView out(y, n);
  out *= row_scales * x_scale;
  if (bias != nullptr) out += ConstArrayView(bias, n);
  if (addend != nullptr) out += ConstArrayView(addend, n);
  ApplyActivation(act, y, n);
}

// A step's packed matrix (Step::weight, Step::recurrence) in the storage the step says; int8
// weights need Int8ScratchFloats of scratch.
void StepGemv(const Step& s, const float* w, int64_t n, int64_t k, const float* x, const float* bias,
              const float* addend, const Activation& act, float* y, float* scratch) {
  switch (s.weights) {
    case WeightPrecision::kBfloat16:
      GemvBf16(reinterpret_cast<const uint32_t*>(w), n, k, x, bias, addend, act, y);
      break;
    case WeightPrecision::kInt8:
      GemvInt8(reinterpret_cast<const uint32_t*>(w), n, k, x, bias, addend, act, y, scratch);
      break;
    default:
      Gemv(w, n, k, x, bias, addend, act, y);
      break;
  }
}

// Where the matrix after a packed n x k one starts, in 4-byte units (a float or a packed word).
int64_t StepPackedUnits(const Step& s, int64_t n, int64_t k) {
  switch (s.weights) {
    case WeightPrecision::kBfloat16:
      return PackedPairs(n, k);
    case WeightPrecision::kInt8:
      return PackedInt8Units(n, k);
    default:
      return PackedFloats(n, k);
  }
}

// Scratch a recurrent step needs after its gate buffers for int8 products: its inputs x and h are
// quantised one at a time into the same place.
int64_t RnnInt8Scratch(const Step& s) {
  return s.weights == WeightPrecision::kInt8 ? Int8ScratchFloats(std::max(s.input_size, s.hidden)) : 0;
}

void AddRowBias(const float* bias, float* y, int64_t rows, int64_t cols) {
  for (int64_t r = 0; r < rows; ++r) {
    ArrayView(y + r * cols, cols) += ConstArrayView(bias, cols);
  }
}

// Y[m,n] = act(A[m,k] * W^T + bias): one pass over the packed W per row of A.
void GemmStep(const Step& s, float* const* v) {
  const float* a = v[s.inputs[0]];
  const float* bias = s.bias >= 0 ? v[s.bias] : nullptr;
  float* y = v[s.outputs[0]];
  float* scratch = s.scratch >= 0 ? v[s.scratch] : nullptr;
  for (int64_t r = 0; r < s.m; ++r)
    StepGemv(s, v[s.weight], s.n, s.k, a + r * s.k, bias, nullptr, s.act, y + r * s.n, scratch);
}

void MatMulStep(const Step& s, float* const* v) {
  const float* a = v[s.inputs[0]];
  const float* b = v[s.inputs[1]];
  float* y = v[s.outputs[0]];
  for (size_t i = 0; i < s.a_offsets.size(); ++i) {
    TiledProduct(a + s.a_offsets[i], s.k, ConstRowView(b + s.b_offsets[i], s.k, s.n, Stride(s.n)),
                 y + static_cast<int64_t>(i) * s.m * s.n, s.n, s.m, s.k, s.n);
  }
  if (s.bias >= 0) AddRowBias(v[s.bias], y, static_cast<int64_t>(s.a_offsets.size()) * s.m, s.n);
  ApplyActivation(s.act, y, static_cast<int64_t>(s.a_offsets.size()) * s.m * s.n);
}

bool IsPointwiseConv(const Window& w) {
  return w.kernel_h == 1 && w.kernel_w == 1 && w.stride_h == 1 && w.stride_w == 1 && w.pad_top == 0 &&
         w.pad_left == 0 && w.pad_bottom == 0 && w.pad_right == 0;
}

// Output positions o in [0, out) whose input index o*stride - pad + offset falls in [0, size).
void ValidRange(int64_t out, int64_t stride, int64_t pad, int64_t offset, int64_t size, int64_t* lo,
                int64_t* hi) {
  const int64_t shift = pad - offset;  // o*stride >= shift and o*stride < size + shift
  *lo = shift <= 0 ? 0 : (shift + stride - 1) / stride;
  *hi = size + shift <= 0 ? 0 : std::min(out, (size + shift - 1) / stride + 1);
  *lo = std::min(*lo, *hi);
}

// Unfolds the receptive fields of `channels` input planes into rows of col
// [channels*kh*kw, out_h*out_w] (row-major), zero where the window hits padding.
void Im2Col(const Window& w, const float* in, int64_t channels, float* col) {
  const int64_t out_hw = w.out_height * w.out_width;
  for (int64_t c = 0; c < channels; ++c) {
    const float* plane = in + c * w.height * w.width;
    for (int64_t ki = 0; ki < w.kernel_h; ++ki) {
      for (int64_t kj = 0; kj < w.kernel_w; ++kj) {
        float* row = col + ((c * w.kernel_h + ki) * w.kernel_w + kj) * out_hw;
        int64_t x_lo = 0, x_hi = 0;
        ValidRange(w.out_width, w.stride_w, w.pad_left, kj * w.dilation_w, w.width, &x_lo, &x_hi);
        for (int64_t oy = 0; oy < w.out_height; ++oy) {
          const int64_t iy = oy * w.stride_h - w.pad_top + ki * w.dilation_h;
          float* dst = row + oy * w.out_width;
          if (iy < 0 || iy >= w.height) {
            std::fill(dst, dst + w.out_width, 0.0f);
            continue;
          }
          std::fill(dst, dst + x_lo, 0.0f);
          std::fill(dst + x_hi, dst + w.out_width, 0.0f);
          const float* src = plane + iy * w.width - w.pad_left + kj * w.dilation_w;
          if (w.stride_w == 1) {
            std::copy(src + x_lo, src + x_hi, dst + x_lo);
          } else {
            for (int64_t ox = x_lo; ox < x_hi; ++ox) dst[ox] = src[ox * w.stride_w];
          }
        }
      }
    }
  }
}

// ConvMethod::kPositions: per position, gather its receptive field [C/g * kh * kw]
// and multiply it by the group's weights, packed by PackPanels, with bias and activation fused.
void ConvPositionsStep(const Step& s, float* const* v) {
  const Window& w = s.window;
  const float* in = v[s.inputs[0]];
  float* y = v[s.outputs[0]];
  const int64_t cg = w.channels / w.groups;
  const int64_t mg = w.out_channels / w.groups;
  const int64_t patch = cg * w.kernel_h * w.kernel_w;
  const int64_t out_hw = w.out_height * w.out_width;
  const int64_t span_h = (w.kernel_h - 1) * w.dilation_h + 1, span_w = (w.kernel_w - 1) * w.dilation_w + 1;
  const int64_t* offsets = s.window_offsets.data();
  float* field = v[s.scratch];
  float* column = field + patch;  // [mg], one output position
  for (int64_t g = 0; g < w.groups; ++g) {
    const float* group_in = in + g * cg * w.height * w.width;
    const float* weights = v[s.weight] + g * PackedFloats(mg, patch);
    const float* bias = s.bias >= 0 ? v[s.bias] + g * mg : nullptr;
    for (int64_t oy = 0; oy < w.out_height; ++oy) {
      const int64_t y0 = oy * w.stride_h - w.pad_top;
      for (int64_t ox = 0; ox < w.out_width; ++ox) {
        const int64_t x0 = ox * w.stride_w - w.pad_left;
        if (y0 >= 0 && y0 + span_h <= w.height && x0 >= 0 && x0 + span_w <= w.width) {
          const float* corner = group_in + y0 * w.width + x0;
          for (int64_t q = 0; q < patch; ++q) field[q] = corner[offsets[q]];
        } else {  // the window reaches into the padding
          float* f = field;
          for (int64_t c = 0; c < cg; ++c) {
            for (int64_t ki = 0; ki < w.kernel_h; ++ki) {
              const int64_t iy = y0 + ki * w.dilation_h;
              for (int64_t kj = 0; kj < w.kernel_w; ++kj) {
                const int64_t ix = x0 + kj * w.dilation_w;
                const bool inside = iy >= 0 && iy < w.height && ix >= 0 && ix < w.width;
                *f++ = inside ? group_in[(c * w.height + iy) * w.width + ix] : 0.0f;
              }
            }
          }
        }
        Gemv(weights, mg, patch, field, bias, nullptr, s.act, column);
        float* out = y + g * mg * out_hw + oy * w.out_width + ox;
        for (int64_t o = 0; o < mg; ++o) out[o * out_hw] = column[o];
      }
    }
  }
}

// Weights are [out_channels, channels/groups * kh * kw] row-major: per group one GEMM
// Y_g[M/g, out_hw] = W_g * col_g.
void ConvStep(const Step& s, float* const* v) {
  const Window& w = s.window;
  if (s.conv == ConvMethod::kPositions) {
    ConvPositionsStep(s, v);
    return;
  }
  if (s.conv == ConvMethod::kDirect) {
    const float* bias = s.bias >= 0 ? v[s.bias] : nullptr;
#if defined(__x86_64__)
    if (kAvx512) {
      avx512::VectorDirectConv(w, v[s.inputs[0]], v[s.weight], s.window_offsets.data(), bias, s.act,
                               v[s.scratch], v[s.outputs[0]]);
      return;
    }
#endif
    VectorDirectConv(w, v[s.inputs[0]], v[s.weight], s.window_offsets.data(), bias, s.act, v[s.scratch],
                     v[s.outputs[0]]);
    return;
  }
  const float* in = v[s.inputs[0]];
  const float* weights = v[s.weight];
  float* y = v[s.outputs[0]];
  const int64_t cg = w.channels / w.groups;
  const int64_t mg = w.out_channels / w.groups;
  const int64_t patch = cg * w.kernel_h * w.kernel_w;
  const int64_t out_hw = w.out_height * w.out_width;
  const bool pointwise = IsPointwiseConv(w);
  for (int64_t g = 0; g < w.groups; ++g) {
    const float* group_in = in + g * cg * w.height * w.width;
    const float* col = group_in;
    if (!pointwise) {
      Im2Col(w, group_in, cg, v[s.scratch]);
      col = v[s.scratch];
    }
    TiledProduct(weights + g * mg * patch, patch, ConstRowView(col, patch, out_hw, Stride(out_hw)),
                 y + g * mg * out_hw, out_hw, mg, patch, out_hw);
  }
  if (s.bias >= 0) {
    const float* bias = v[s.bias];
    for (int64_t c = 0; c < w.out_channels; ++c) ArrayView(y + c * out_hw, out_hw) += bias[c];
  }
  ApplyActivation(s.act, y, w.out_channels * out_hw);
}

// Max pooling whose windows all lie inside the input (no padding reached, dilation 1): the
// common torch MaxPool2d(k) case, without per-tap bounds.
bool PoolWindowsInside(const Window& w) {
  return w.dilation_h == 1 && w.dilation_w == 1 && w.pad_top == 0 && w.pad_left == 0 &&
         (w.out_height - 1) * w.stride_h + w.kernel_h <= w.height &&
         (w.out_width - 1) * w.stride_w + w.kernel_w <= w.width;
}

void MaxPoolInside(const Window& w, const float* in, float* y) {
  for (int64_t c = 0; c < w.channels; ++c) {
    const float* plane = in + c * w.height * w.width;
    for (int64_t oy = 0; oy < w.out_height; ++oy) {
      float* out = y + (c * w.out_height + oy) * w.out_width;
      const float* top = plane + oy * w.stride_h * w.width;
      for (int64_t ox = 0; ox < w.out_width; ++ox) out[ox] = top[ox * w.stride_w];
      for (int64_t ky = 0; ky < w.kernel_h; ++ky) {
        const float* row = top + ky * w.width;
        for (int64_t kx = (ky == 0 ? 1 : 0); kx < w.kernel_w; ++kx) {
          for (int64_t ox = 0; ox < w.out_width; ++ox) out[ox] = std::max(out[ox], row[ox * w.stride_w + kx]);
        }
      }
    }
  }
}

template <bool max_pool>
void PoolWindows(const Step& s, float* const* v) {
  const Window& w = s.window;
  const float* in = v[s.inputs[0]];
  float* y = v[s.outputs[0]];
  if (max_pool && PoolWindowsInside(w)) {
#if defined(__x86_64__)
    if (kAvx512) {
      avx512::VectorMaxPool(w, in, v[s.scratch], y);
      return;
    }
#endif
    if (kVectorKernels) {
      VectorMaxPool(w, in, v[s.scratch], y);
    } else {
      MaxPoolInside(w, in, y);
    }
    return;
  }
  for (int64_t c = 0; c < w.channels; ++c) {
    const float* plane = in + c * w.height * w.width;
    for (int64_t oy = 0; oy < w.out_height; ++oy) {
      const int64_t y0 = oy * w.stride_h - w.pad_top;
      // Window taps inside the input, as a tap range (dilation keeps taps on a grid).
      int64_t ky_lo = 0, ky_hi = w.kernel_h;
      while (ky_lo < ky_hi && y0 + ky_lo * w.dilation_h < 0) ++ky_lo;
      while (ky_hi > ky_lo && y0 + (ky_hi - 1) * w.dilation_h >= w.height) --ky_hi;
      for (int64_t ox = 0; ox < w.out_width; ++ox) {
        const int64_t x0 = ox * w.stride_w - w.pad_left;
        int64_t kx_lo = 0, kx_hi = w.kernel_w;
        while (kx_lo < kx_hi && x0 + kx_lo * w.dilation_w < 0) ++kx_lo;
        while (kx_hi > kx_lo && x0 + (kx_hi - 1) * w.dilation_w >= w.width) --kx_hi;
        float acc = max_pool ? -std::numeric_limits<float>::infinity() : 0.0f;
        for (int64_t ky = ky_lo; ky < ky_hi; ++ky) {
          const float* row = plane + (y0 + ky * w.dilation_h) * w.width + x0;
          for (int64_t kx = kx_lo; kx < kx_hi; ++kx) {
            const float x = row[kx * w.dilation_w];
            if constexpr (max_pool) {
              acc = std::max(acc, x);
            } else {
              acc += x;
            }
          }
        }
        if constexpr (!max_pool) {
          int64_t count = (ky_hi - ky_lo) * (kx_hi - kx_lo);
          if (w.count_include_pad) {
            // Padded positions count, positions past the padding (ceil_mode) do not.
            const int64_t h_end = std::min(y0 + w.kernel_h, w.height + w.pad_bottom);
            const int64_t w_end = std::min(x0 + w.kernel_w, w.width + w.pad_right);
            count = (h_end - y0) * (w_end - x0);
          }
          acc = count > 0 ? acc / static_cast<float>(count) : 0.0f;
        }
        y[(c * w.out_height + oy) * w.out_width + ox] = acc;
      }
    }
  }
}

// Pooling, then the activation fused into it (MaxPool + ELU in the depth encoder).
template <bool max_pool>
void PoolStep(const Step& s, float* const* v) {
  PoolWindows<max_pool>(s, v);
  const Window& w = s.window;
  ApplyActivation(s.act, v[s.outputs[0]], w.channels * w.out_height * w.out_width);
}

void GlobalAveragePoolStep(const Step& s, float* const* v) {
  const int64_t plane = s.inner;
  const float* in = v[s.inputs[0]];
  float* y = v[s.outputs[0]];
  for (int64_t c = 0; c < s.outer; ++c) {
    y[c] = ConstArrayView(in + c * plane, plane).sum() / static_cast<float>(plane);
  }
}

void ChannelAffineStep(const Step& s, float* const* v) {
  const float* in = v[s.inputs[0]];
  const float* scale = v[s.weight];
  const float* shift = v[s.bias];
  float* y = v[s.outputs[0]];
  const int64_t channels = s.window.channels;
  for (int64_t r = 0; r < s.outer; ++r) {
    const int64_t c = r % channels;
    ArrayView(y + r * s.inner, s.inner) = ConstArrayView(in + r * s.inner, s.inner) * scale[c] + shift[c];
  }
  ApplyActivation(s.act, y, s.outer * s.inner);
}

void ReduceStep(const Step& s, float* const* v) {
  const float* in = v[s.inputs[0]];
  float* y = v[s.outputs[0]];
  const int rank = static_cast<int>(s.reduce_in_dims.size());
  const int64_t out_count = s.m;
  const float init = s.reduce == ReduceFn::kMax ? -std::numeric_limits<float>::infinity() : 0.0f;
  std::fill(y, y + out_count, init);
  int64_t in_strides[kMaxRank] = {};
  int64_t stride = 1;
  for (int i = rank - 1; i >= 0; --i) {
    in_strides[i] = stride;
    stride *= s.reduce_in_dims[i];
  }
  const int64_t* strides[2] = {in_strides, s.reduce_out_strides.data()};
  int64_t offsets[2] = {0, 0};
  const int64_t out_inner = rank ? s.reduce_out_strides[rank - 1] : 0;
  const ReduceFn fn = s.reduce;
  ForEachRow<2>(rank, s.reduce_in_dims.data(), strides, offsets, [&](const int64_t* off, int64_t n) {
    const float* x = in + off[0];
    float* o = y + off[1];
    for (int64_t j = 0; j < n; ++j) {
      float& acc = o[j * out_inner];
      switch (fn) {
        case ReduceFn::kMax:
          acc = std::max(acc, x[j]);
          break;
        case ReduceFn::kL2:
          acc += x[j] * x[j];
          break;
        default:
          acc += x[j];
          break;
      }
    }
  });
  if (fn == ReduceFn::kMean) {
    ArrayView(y, out_count) /= static_cast<float>(s.reduce_count);
  } else if (fn == ReduceFn::kL2) {
    ArrayView(y, out_count) = ArrayView(y, out_count).sqrt();
  }
}

void SoftmaxStep(const Step& s, float* const* v) {
  const float* in = v[s.inputs[0]];
  float* y = v[s.outputs[0]];
  const int64_t n = s.n;
  for (int64_t o = 0; o < s.outer; ++o) {
    for (int64_t i = 0; i < s.inner; ++i) {
      const float* x = in + o * n * s.inner + i;
      float* out = y + o * n * s.inner + i;
      float peak = -std::numeric_limits<float>::infinity();
      for (int64_t j = 0; j < n; ++j) peak = std::max(peak, x[j * s.inner]);
      float sum = 0.0f;
      for (int64_t j = 0; j < n; ++j) {
        out[j * s.inner] = std::exp(x[j * s.inner] - peak);
        sum += out[j * s.inner];
      }
      for (int64_t j = 0; j < n; ++j) out[j * s.inner] /= sum;
    }
  }
}

constexpr Activation kIdentity{};
constexpr Activation kSigmoid{UnaryFn::kSigmoid, 0.0f, 0.0f};
constexpr Activation kTanh{UnaryFn::kTanh, 0.0f, 0.0f};

// ONNX GRU, gates z, r, h (PyTorch's update, reset, new). W is packed as one [3H, I] matrix. R is
// one [3H, H] matrix with linear_before_reset (every gate multiplies h), else a [2H, H] matrix
// (z, r) followed by an [H, H] one (the candidate multiplies r * h). bias is [Wb(3H), Rb(3H)].
// Scratch: gx [3H] = W x + Wb, gh [3H] = z, r, candidate, h [H], rh [H] = r * h, then the int8
// products' (RnnInt8Scratch); batch rows run one after another.
void GruStep(const Step& s, float* const* v) {
  const int64_t hidden = s.hidden, gates = 3 * hidden;
  float* gx = v[s.scratch];
  float* gh = gx + gates;
  float* h = gh + gates;
  float* rh = h + hidden;
  float* products = rh + hidden;
  const float* w = v[s.weight];
  const float* r = v[s.recurrence];
  const float* wb = v[s.bias];
  const float* rb = wb + gates;
  float* y = s.outputs[0] >= 0 ? v[s.outputs[0]] : nullptr;
  float* y_h = s.outputs.size() > 1 && s.outputs[1] >= 0 ? v[s.outputs[1]] : nullptr;
  ArrayView z(gh, hidden), reset(gh + hidden, hidden), candidate(gh + 2 * hidden, hidden), state(h, hidden);
  for (int64_t b = 0; b < s.batch; ++b) {
    if (s.inputs[1] >= 0) {
      std::memcpy(h, v[s.inputs[1]] + b * hidden, sizeof(float) * hidden);
    } else {
      std::fill(h, h + hidden, 0.0f);
    }
    for (int64_t t = 0; t < s.seq; ++t) {
      const float* xt = v[s.inputs[0]] + (t * s.batch + b) * s.input_size;
      StepGemv(s, w, gates, s.input_size, xt, wb, nullptr, kIdentity, gx, products);
      if (s.linear_before_reset) {
        // candidate = tanh(Wn x + Wbn + r * (Rn h + Rbn))
        StepGemv(s, r, gates, hidden, h, rb, nullptr, kIdentity, gh, products);
        ArrayView(gh, 2 * hidden) += ConstArrayView(gx, 2 * hidden);
        ApplyActivation(kSigmoid, gh, 2 * hidden);
        candidate = ConstArrayView(gx + 2 * hidden, hidden) + reset * candidate;
        ApplyActivation(kTanh, gh + 2 * hidden, hidden);
      } else {
        // candidate = tanh(Wn x + Wbn + Rn (r * h) + Rbn)
        StepGemv(s, r, 2 * hidden, hidden, h, rb, gx, kSigmoid, gh, products);
        ArrayView(rh, hidden) = reset * state;
        StepGemv(s, r + StepPackedUnits(s, 2 * hidden, hidden), hidden, hidden, rh, rb + 2 * hidden,
                 gx + 2 * hidden, kTanh, gh + 2 * hidden, products);
      }
      state = (1.0f - z) * candidate + z * state;
      if (y != nullptr) std::memcpy(y + (t * s.batch + b) * hidden, h, sizeof(float) * hidden);
    }
    if (y_h != nullptr) std::memcpy(y_h + b * hidden, h, sizeof(float) * hidden);
  }
}

// ONNX LSTM, gates i, o, f, c; W packed as one [4H, I] matrix, R as one [4H, H]; bias
// [Wb(4H), Rb(4H)]. Scratch: gx [4H] = W x + Wb, gates [4H], h [H], c [H], then the int8
// products' (RnnInt8Scratch).
void LstmStep(const Step& s, float* const* v) {
  const int64_t hidden = s.hidden, gate_rows = 4 * hidden;
  float* gx = v[s.scratch];
  float* gates = gx + gate_rows;
  float* h = gates + gate_rows;
  float* c = h + hidden;
  float* products = c + hidden;
  const float* wb = v[s.bias];
  float* y = s.outputs[0] >= 0 ? v[s.outputs[0]] : nullptr;
  ArrayView in_gate(gates, hidden), out_gate(gates + hidden, hidden), forget_gate(gates + 2 * hidden, hidden);
  ArrayView cell(gates + 3 * hidden, hidden), cs(c, hidden), hs(h, hidden);
  for (int64_t b = 0; b < s.batch; ++b) {
    for (int state = 0; state < 2; ++state) {
      float* dst = state == 0 ? h : c;
      const int input = s.inputs[1 + state];
      if (input >= 0) {
        std::memcpy(dst, v[input] + b * hidden, sizeof(float) * hidden);
      } else {
        std::fill(dst, dst + hidden, 0.0f);
      }
    }
    for (int64_t t = 0; t < s.seq; ++t) {
      const float* xt = v[s.inputs[0]] + (t * s.batch + b) * s.input_size;
      StepGemv(s, v[s.weight], gate_rows, s.input_size, xt, wb, nullptr, kIdentity, gx, products);
      StepGemv(s, v[s.recurrence], gate_rows, hidden, h, wb + gate_rows, gx, kIdentity, gates, products);
      ApplyActivation(kSigmoid, gates, 3 * hidden);
      ApplyActivation(kTanh, gates + 3 * hidden, hidden);
      cs = forget_gate * cs + in_gate * cell;
      hs = cs;
      ApplyActivation(kTanh, h, hidden);
      hs *= out_gate;
      if (y != nullptr) std::memcpy(y + (t * s.batch + b) * hidden, h, sizeof(float) * hidden);
    }
    for (int state = 0; state < 2; ++state) {
      const size_t out = 1 + state;
      if (s.outputs.size() > out && s.outputs[out] >= 0) {
        std::memcpy(v[s.outputs[out]] + b * hidden, state == 0 ? h : c, sizeof(float) * hidden);
      }
    }
  }
}

}  // namespace

ConvMethod ChooseConv(const Window& w) {
  if (w.out_height * w.out_width <= kConvByPositionsMax) return ConvMethod::kPositions;
  const bool unpadded = w.pad_top == 0 && w.pad_left == 0 && w.pad_bottom == 0 && w.pad_right == 0;
  if (kVectorKernels && w.groups == 1 && w.stride_h == 1 && w.stride_w == 1 && unpadded &&
      DirectConvPositions(w) >= kDirectConvMinPositions) {
    return ConvMethod::kDirect;
  }
  return ConvMethod::kUnfold;
}

std::vector<float> PackConvWeights(const float* w, const Window& win, ConvMethod method) {
  const int64_t mg = win.out_channels / win.groups;
  const int64_t patch = win.channels / win.groups * win.kernel_h * win.kernel_w;
  std::vector<float> packed;
  switch (method) {
    case ConvMethod::kPositions:
      for (int64_t g = 0; g < win.groups; ++g) {
        const std::vector<float> block = PackPanels(w + g * mg * patch, mg, patch);
        packed.insert(packed.end(), block.begin(), block.end());
      }
      break;
    case ConvMethod::kDirect: {
      const int64_t quads = (win.out_channels + kDirectConvChannels - 1) / kDirectConvChannels;
      packed.assign(quads * patch * kDirectConvChannels, 0.0f);
      for (int64_t m = 0; m < win.out_channels; ++m) {
        float* quad = packed.data() + m / kDirectConvChannels * patch * kDirectConvChannels;
        for (int64_t q = 0; q < patch; ++q)
          quad[q * kDirectConvChannels + m % kDirectConvChannels] = w[m * patch + q];
      }
      break;
    }
    default:
      packed.assign(w, w + win.out_channels * patch);
      break;
  }
  return packed;
}

std::vector<int64_t> ConvWindowOffsets(const Window& w) {
  std::vector<int64_t> offsets;
  for (int64_t c = 0; c < w.channels / w.groups; ++c) {
    for (int64_t ki = 0; ki < w.kernel_h; ++ki) {
      for (int64_t kj = 0; kj < w.kernel_w; ++kj) {
        offsets.push_back((c * w.height + ki * w.dilation_h) * w.width + kj * w.dilation_w);
      }
    }
  }
  return offsets;
}

int64_t PaddedRows(int64_t n) { return (n + kPanelRows - 1) / kPanelRows * kPanelRows; }

int64_t PackedFloats(int64_t n, int64_t k) { return PaddedRows(n) * k; }

std::vector<float> PackPanels(const float* w, int64_t n, int64_t k) { return PackPanelGroups(w, n, k); }

void Gemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
          const Activation& act, float* y) {
  kGemv(w, n, k, x, bias, addend, act, y);
}

void PortableGemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias,
                  const float* addend, const Activation& act, float* y) {
  PortablePanelGemv(w, n, k, x, bias, addend, act, y);
}

uint16_t RoundToBf16(float f) {
  uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof(bits));
  // A NaN whose payload sits in the low half alone would round to infinity: keep it a NaN.
  if ((bits & 0x7FFFFFFFu) > 0x7F800000u) return static_cast<uint16_t>((bits >> 16) | 0x0040u);
  // Adding 0x7FFF rounds the upper half to nearest; the extra 1 when it is odd breaks ties to even.
  // Finite values past the largest bf16 round to infinity, as they should.
  bits += 0x7FFFu + ((bits >> 16) & 1u);
  return static_cast<uint16_t>(bits >> 16);
}

float Bf16ToFloat(uint16_t h) {
  const uint32_t bits = static_cast<uint32_t>(h) << 16;
  float f = 0.0f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

int64_t PackedPairs(int64_t n, int64_t k) { return PackedFloats(n, (k + 1) / 2); }

std::vector<uint32_t> PackPanelsBf16(const float* w, int64_t n, int64_t k) {
  const int64_t pairs = (k + 1) / 2;
  std::vector<uint32_t> words(static_cast<size_t>(n * pairs), 0u);
  for (int64_t r = 0; r < n; ++r) {
    for (int64_t q = 0; q < k; ++q) {
      const uint32_t h = RoundToBf16(w[r * k + q]);
      words[r * pairs + q / 2] |= q % 2 == 0 ? h << 16 : h;
    }
  }
  return PackPanelGroups(words.data(), n, pairs);
}

void GemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
              const float* addend, const Activation& act, float* y) {
  kGemvBf16(w, n, k, x, bias, addend, act, y);
}

void PortableGemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                      const float* addend, const Activation& act, float* y) {
  PortablePanelGemv(w, n, k, x, bias, addend, act, y);
}

int64_t PackedQuads(int64_t n, int64_t k) { return PackedFloats(n, (k + 3) / 4); }

int64_t PackedInt8Units(int64_t n, int64_t k) { return PackedQuads(n, k) + 2 * PaddedRows(n); }

std::vector<uint32_t> PackPanelsInt8(const float* w, int64_t n, int64_t k) {
  const int64_t quads = (k + 3) / 4, rows = PaddedRows(n);
  std::vector<uint32_t> words(static_cast<size_t>(n * quads), 0u);
  std::vector<float> scales(static_cast<size_t>(rows), 0.0f);
  std::vector<uint32_t> sums(static_cast<size_t>(rows), 0u);
  for (int64_t r = 0; r < n; ++r) {
    const float* row = w + r * k;
    float peak = 0.0f;
    bool finite = true;
    for (int64_t q = 0; q < k; ++q) {
      finite = finite && std::isfinite(row[q]);
      peak = std::max(peak, std::fabs(row[q]));
    }
    if (!finite) {  // its outputs become NaN, as they would in float32 (weights stay zero)
      scales[r] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    const float scale = peak / 127.0f;
    if (!(scale > 0.0f)) continue;  // a zero row (or one too small to scale) stays zero
    scales[r] = scale;
    uint32_t sum = 0;
    for (int64_t q = 0; q < k; ++q) {
      const float rounded = std::max(-127.0f, std::min(127.0f, std::nearbyint(row[q] / scale)));
      const uint32_t value = static_cast<uint32_t>(static_cast<int32_t>(rounded));
      words[r * quads + q / 4] |= (value & 0xFFu) << (8 * (q % 4));
      sum += value;
    }
    // Modulo 2^32 (it can exceed int32 near kInt8MaxColumns): the kernels subtract it that way.
    sums[r] = 128u * sum;
  }
  std::vector<uint32_t> packed = PackPanelGroups(words.data(), n, quads);
  packed.resize(static_cast<size_t>(PackedInt8Units(n, k)));
  std::memcpy(packed.data() + PackedQuads(n, k), scales.data(), sizeof(float) * scales.size());
  std::memcpy(packed.data() + PackedQuads(n, k) + rows, sums.data(), sizeof(uint32_t) * sums.size());
  return packed;
}

float QuantizeInput(const float* x, int64_t k, int8_t* xq) {
#if defined(__x86_64__)
  if (kAvx512) return avx512::VectorQuantizeInput(x, k, xq);
#endif
  return kVectorKernels ? VectorQuantizeInput(x, k, xq) : PortableQuantizeInput(x, k, xq);
}

float PortableQuantizeInput(const float* x, int64_t k, int8_t* xq) {
  std::fill(xq, xq + (k + 3) / 4 * 4, int8_t{0});
  float peak = 0.0f;
  bool finite = true;
  for (int64_t q = 0; q < k; ++q) {
    const float magnitude = std::fabs(x[q]);
    finite = finite && magnitude <= std::numeric_limits<float>::max();  // false for NaN too
    peak = std::max(peak, magnitude);
  }
  if (!finite) return std::numeric_limits<float>::quiet_NaN();
  if (peak < kInt8InputFloor) return 0.0f;
  const float inverse = 127.0f / peak;
  for (int64_t q = 0; q < k; ++q) {
    // kInt8Rounding rounds to an integer (nearest, ties to even) by addition: after the clamp, so
    // that no multiply-add can fuse the scaling into it.
    const float scaled = std::max(-127.0f, std::min(127.0f, x[q] * inverse));
    xq[q] = static_cast<int8_t>((scaled + kInt8Rounding) - kInt8Rounding);
  }
  return peak / 127.0f;
}

void PortableInt8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums) {
  const int64_t quads = (k + 3) / 4;
  const int64_t panels = (n + kPanelRows - 1) / kPanelRows;
  for (int64_t p = 0; p < panels; p += kPanelGroup) {
    // A group of up to kPanelGroup panels: per word column, each row's four weights times the
    // column's four inputs (PackPanelsInt8's layout).
    const int64_t group_rows = std::min(kPanelGroup, panels - p) * kPanelRows;
    const uint32_t* group = w + p * kPanelRows * quads;
    int32_t acc[kPanelGroup * kPanelRows] = {};
    for (int64_t j = 0; j < quads; ++j) {
      const int32_t x0 = xq[4 * j], x1 = xq[4 * j + 1], x2 = xq[4 * j + 2], x3 = xq[4 * j + 3];
      const uint32_t* column = group + j * group_rows;
      for (int64_t r = 0; r < group_rows; ++r) {
        const uint32_t word = column[r];
        acc[r] += static_cast<int8_t>(word & 0xFFu) * x0 + static_cast<int8_t>((word >> 8) & 0xFFu) * x1 +
                  static_cast<int8_t>((word >> 16) & 0xFFu) * x2 + static_cast<int8_t>(word >> 24) * x3;
      }
    }
    const int64_t row = p * kPanelRows;
    for (int64_t r = 0; r < std::min(group_rows, n - row); ++r) sums[row + r] = static_cast<float>(acc[r]);
  }
}

int64_t Int8ScratchFloats(int64_t k) { return (k + 3) / 4; }

void GemvInt8(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
              const Activation& act, float* y, float* scratch) {
  Int8Gemv(&QuantizeInput, kInt8Products, w, n, k, x, bias, addend, act, y, scratch);
}

void PortableGemvInt8(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                      const float* addend, const Activation& act, float* y, float* scratch) {
  Int8Gemv(&PortableQuantizeInput, &PortableInt8Products, w, n, k, x, bias, addend, act, y, scratch);
}

void ApplyActivation(const Activation& act, float* data, int64_t n) {
  if (kVectorKernels && VectorSupports(act.fn)) {
#if defined(__x86_64__)
    if (kAvx512) {
      avx512::VectorActivation(act, data, n);
      return;
    }
#endif
    VectorActivation(act, data, n);
  } else {
    PortableActivation(act, data, n);
  }
}

void PortableActivation(const Activation& act, float* data, int64_t n) {
  ArrayView x(data, n);
  const float alpha = act.alpha;
  switch (act.fn) {
    case UnaryFn::kIdentity:
      break;
    case UnaryFn::kRelu:
      x = x.max(0.0f);
      break;
    // Written with min/max rather than select() so that Eigen vectorises them (exp included).
    case UnaryFn::kLeakyRelu:
      x = x.max(0.0f) + alpha * x.min(0.0f);
      break;
    case UnaryFn::kElu:
      x = x.max(0.0f) + alpha * (x.min(0.0f).exp() - 1.0f);
      break;
    case UnaryFn::kSelu:
      x = act.beta * (x.max(0.0f) + alpha * (x.min(0.0f).exp() - 1.0f));
      break;
    case UnaryFn::kTanh:
      x = x.tanh();
      break;
    case UnaryFn::kSigmoid:
      x = 1.0f / (1.0f + (-x).exp());
      break;
    case UnaryFn::kSoftplus:
      // log(1 + e^x), exact for large x where e^x overflows.
      for (int64_t i = 0; i < n; ++i) data[i] = data[i] > 20.0f ? data[i] : std::log1p(std::exp(data[i]));
      break;
    case UnaryFn::kClip:
      x = x.max(alpha).min(act.beta);
      break;
    case UnaryFn::kExp:
      x = x.exp();
      break;
    case UnaryFn::kSqrt:
      x = x.sqrt();
      break;
    case UnaryFn::kNeg:
      x = -x;
      break;
    case UnaryFn::kAbs:
      x = x.abs();
      break;
    case UnaryFn::kPowScalar:
      if (alpha == 2.0f) {
        x = x.square();
      } else if (alpha == 0.5f) {
        x = x.sqrt();
      } else {
        for (int64_t i = 0; i < n; ++i) data[i] = std::pow(data[i], alpha);
      }
      break;
    case UnaryFn::kCount:
      break;
  }
}

void ApplyBinary(BinaryFn fn, const Broadcast& b, const float* x, const float* y, float* out) {
  switch (fn) {
    case BinaryFn::kAdd:
      RunBroadcast(b, x, y, out, [](float p, float q) { return p + q; });
      break;
    case BinaryFn::kSub:
      RunBroadcast(b, x, y, out, [](float p, float q) { return p - q; });
      break;
    case BinaryFn::kMul:
      RunBroadcast(b, x, y, out, [](float p, float q) { return p * q; });
      break;
    case BinaryFn::kDiv:
      RunBroadcast(b, x, y, out, [](float p, float q) { return p / q; });
      break;
    case BinaryFn::kPow:
      RunBroadcast(b, x, y, out, [](float p, float q) { return std::pow(p, q); });
      break;
    case BinaryFn::kCount:
      break;
  }
}

int64_t ScratchFloats(const Step& s) {
  switch (s.op) {
    case Op::kConv:
      if (s.conv == ConvMethod::kPositions) {
        const int64_t groups = s.window.groups;
        return s.window.channels / groups * s.window.kernel_h * s.window.kernel_w +
               s.window.out_channels / groups;
      }
      if (s.conv == ConvMethod::kDirect) return s.window.out_channels * s.window.out_height * s.window.width;
      if (IsPointwiseConv(s.window)) return 0;
      return s.window.channels / s.window.groups * s.window.kernel_h * s.window.kernel_w *
             s.window.out_height * s.window.out_width;
    case Op::kMaxPool:
      return kVectorKernels && PoolWindowsInside(s.window) ? 2 * s.window.width : 0;
    case Op::kGemm:
      return s.weights == WeightPrecision::kInt8 ? Int8ScratchFloats(s.k) : 0;
    case Op::kGru:
      return 8 * s.hidden + RnnInt8Scratch(s);
    case Op::kLstm:
      return 10 * s.hidden + RnnInt8Scratch(s);
    default:
      return 0;
  }
}

void Execute(const Step& s, float* const* v) {
  switch (s.op) {
    case Op::kGemm:
      GemmStep(s, v);
      break;
    case Op::kMatMul:
      MatMulStep(s, v);
      break;
    case Op::kBinary:
      ApplyBinary(s.binary, s.broadcast, v[s.inputs[0]], v[s.inputs[1]], v[s.outputs[0]]);
      ApplyActivation(s.act, v[s.outputs[0]], s.m);
      break;
    case Op::kUnary: {
      const float* in = v[s.inputs[0]];
      float* out = v[s.outputs[0]];
      if (in != out) std::memcpy(out, in, sizeof(float) * s.m);
      ApplyActivation(s.act, out, s.m);
      break;
    }
    case Op::kConv:
      ConvStep(s, v);
      break;
    case Op::kMaxPool:
      PoolStep<true>(s, v);
      break;
    case Op::kAveragePool:
      PoolStep<false>(s, v);
      break;
    case Op::kGlobalAveragePool:
      GlobalAveragePoolStep(s, v);
      break;
    case Op::kChannelAffine:
      ChannelAffineStep(s, v);
      break;
    case Op::kCopy:
      if (s.fill) std::fill(v[s.outputs[0]], v[s.outputs[0]] + s.m, s.act.alpha);
      for (const StridedCopy& c : s.copies) RunStridedCopy<float>(c, v[c.src], v[c.dst]);
      break;
    case Op::kReduce:
      ReduceStep(s, v);
      break;
    case Op::kSoftmax:
      SoftmaxStep(s, v);
      break;
    case Op::kGru:
      GruStep(s, v);
      break;
    case Op::kLstm:
      LstmStep(s, v);
      break;
    case Op::kCount:
      break;
  }
}

}  // namespace burrow::policy::engine::internal

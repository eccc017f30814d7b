#pragma once
// Kernels of the engine. Templates here are shared by the runtime (float) and by load-time
// constant folding of shape arithmetic (int64); Execute() dispatches one step at run time.
// Nothing here allocates, locks or does I/O.

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "policy/engine/internal/program.h"

namespace burrow::policy::engine::internal {

// Walks an index space of `rank` dims (innermost last) keeping one running offset per operand.
// body(offsets, inner_count) handles one innermost row.
template <int kOperands, typename Body>
void ForEachRow(int rank, const int64_t* shape, const int64_t* const* strides, int64_t* offsets, Body body) {
  if (rank == 0) {
    body(offsets, int64_t{1});
    return;
  }
  const int last = rank - 1;
  int64_t rows = 1;
  for (int i = 0; i < last; ++i) rows *= shape[i];
  if (rows == 0 || shape[last] == 0) return;
  int64_t index[kMaxRank] = {};
  for (int64_t row = 0; row < rows; ++row) {
    body(offsets, shape[last]);
    for (int d = last - 1; d >= 0; --d) {
      ++index[d];
      for (int o = 0; o < kOperands; ++o) offsets[o] += strides[o][d];
      if (index[d] < shape[d]) break;
      for (int o = 0; o < kOperands; ++o) offsets[o] -= strides[o][d] * shape[d];
      index[d] = 0;
    }
  }
}

template <typename T>
void RunStridedCopy(const StridedCopy& c, const T* src, T* dst) {
  const int64_t* strides[2] = {c.src_strides, c.dst_strides};
  int64_t offsets[2] = {c.src_offset, c.dst_offset};
  const int last = c.rank - 1;
  const int64_t ss = c.rank ? c.src_strides[last] : 0;
  const int64_t ds = c.rank ? c.dst_strides[last] : 0;
  ForEachRow<2>(c.rank, c.shape, strides, offsets, [&](const int64_t* off, int64_t n) {
    const T* s = src + off[0];
    T* d = dst + off[1];
    if (ss == 1 && ds == 1) {
      std::copy(s, s + n, d);
    } else {
      for (int64_t j = 0; j < n; ++j) d[j * ds] = s[j * ss];
    }
  });
}

template <typename T, typename F>
void RunBroadcast(const Broadcast& b, const T* x, const T* y, T* out, F f) {
  // The output is contiguous; its strides are implied by the shape.
  int64_t out_strides[kMaxRank] = {};
  int64_t stride = 1;
  for (int i = b.rank - 1; i >= 0; --i) {
    out_strides[i] = stride;
    stride *= b.shape[i];
  }
  const int64_t* strides[3] = {b.a_strides, b.b_strides, out_strides};
  int64_t offsets[3] = {0, 0, 0};
  const int last = b.rank - 1;
  const int64_t as = b.rank ? b.a_strides[last] : 0;
  const int64_t bs = b.rank ? b.b_strides[last] : 0;
  ForEachRow<3>(b.rank, b.shape, strides, offsets, [&](const int64_t* off, int64_t n) {
    const T* xa = x + off[0];
    const T* yb = y + off[1];
    T* o = out + off[2];
    for (int64_t j = 0; j < n; ++j) o[j] = f(xa[j * as], yb[j * bs]);
  });
}

// Weights of Gemm/MatMul and recurrent layers are packed in panels of kPanelRows output rows
// (zero rows pad the last), and panels in groups of up to kPanelGroup: a group of G panels holds,
// column after column, the G*kPanelRows weights of its rows for that column.
constexpr int64_t kPanelRows = 16;
constexpr int64_t kPanelGroup = 4;

// Walks the panel groups of an n-row packed matrix in order: whole groups of kPanelGroup panels,
// then one of the 1 to kPanelGroup - 1 left. Calls group(std::integral_constant<int, G>, row, rows)
// with G the group's panels as a compile-time constant (so a kernel keeps its accumulators in
// registers), `row` its first row and `rows` how many of its rows exist (the last group's padding
// rows do not).
template <typename Group>
inline void ForEachPanelGroup(int64_t n, Group&& group) {
  const int64_t panels = (n + kPanelRows - 1) / kPanelRows;
  int64_t p = 0;
  for (; p + kPanelGroup <= panels; p += kPanelGroup) {
    const int64_t row = p * kPanelRows;
    group(std::integral_constant<int, static_cast<int>(kPanelGroup)>{}, row,
          std::min(kPanelGroup * kPanelRows, n - row));
  }
  const int64_t row = p * kPanelRows;
  static_assert(kPanelGroup == 4, "the tail below handles groups of one to three panels");
  switch (panels - p) {
    case 3:
      group(std::integral_constant<int, 3>{}, row, n - row);
      break;
    case 2:
      group(std::integral_constant<int, 2>{}, row, n - row);
      break;
    case 1:
      group(std::integral_constant<int, 1>{}, row, n - row);
      break;
    default:
      break;
  }
}

// Floats of an n x k matrix once packed.
int64_t PackedFloats(int64_t n, int64_t k);
// Packs a row-major n x k matrix.
std::vector<float> PackPanels(const float* w, int64_t n, int64_t k);

// y[n] = act(W x + bias + addend) for W [n, k] packed by PackPanels; bias and addend may be null.
// Gemv runs VectorGemv (vector_kernels.h) where kVectorKernels, else PortableGemv (Eigen).
void Gemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
          const Activation& act, float* y);
void PortableGemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias,
                  const float* addend, const Activation& act, float* y);

// bfloat16 weights (WeightPrecision::kBfloat16, model.h): the upper 16 bits of a float32 (sign, 8
// exponent bits, 8 significant bits). Two columns share a 32-bit word, column 2j in its upper half
// and 2j + 1 in its lower half (zero past an odd k's last column), so decoding a vector of words is
// one mask and one 16-bit shift of a plain vector load, no shuffles. The words are packed like
// PackPanels packs an n x ceil(k / 2) matrix. Accumulation stays float32.
// Round to nearest, ties to even; a NaN stays a (quiet) NaN of the same sign.
uint16_t RoundToBf16(float f);
float Bf16ToFloat(uint16_t h);
// Words of an n x k matrix once packed as bf16 pairs.
int64_t PackedPairs(int64_t n, int64_t k);
// Packs a row-major n x k float matrix as bf16 pairs, each weight rounded by RoundToBf16.
std::vector<uint32_t> PackPanelsBf16(const float* w, int64_t n, int64_t k);
// As Gemv for W packed by PackPanelsBf16: VectorGemvBf16 where kVectorKernels, else
// PortableGemvBf16.
void GemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
              const float* addend, const Activation& act, float* y);
void PortableGemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                      const float* addend, const Activation& act, float* y);

// int8 weights (WeightPrecision::kInt8, model.h). Row r is stored as w[r,q] = round(W[r,q] / s_r) in
// [-127, 127] with s_r = max_q |W[r,q]| / 127 (0 for a zero row, NaN for a row that is not
// finite). Four columns share a 32-bit word, column 4j + t in bits 8t..8t+7 (zero past k), and the
// words are packed like PackPanels packs an n x ceil(k / 4) matrix; after them follow
// PaddedRows(n) row scales s_r (float) and PaddedRows(n) row sums 128 * sum_q w[r,q] (modulo 2^32,
// for kernels that multiply x_q + 128 as unsigned bytes).
// A product's input is quantised per call the same way (QuantizeInput): s_x = max |x| / 127,
// x_q = round(x / s_x). Then y_r = s_r s_x sum_q w[r,q] x_q[q], and the sum is exact in int32 while
// k <= kInt8MaxColumns (model.h), so every kernel computing it gets the same integers and the
// same output bits.
// Rows of an n-row matrix once padded to whole panels.
int64_t PaddedRows(int64_t n);
// Words of the quads of an n x k matrix (where its row scales start).
int64_t PackedQuads(int64_t n, int64_t k);
// Words of a whole PackPanelsInt8 block: quads, row scales and row sums.
int64_t PackedInt8Units(int64_t n, int64_t k);
// Packs a row-major n x k float matrix as above (k <= kInt8MaxColumns).
std::vector<uint32_t> PackPanelsInt8(const float* w, int64_t n, int64_t k);
// Quantises x[k] into xq (x_q = round(x / s_x), nearest with ties to even, zero-padded to a
// multiple of 4) and returns s_x = max |x| / 127: 0 when x is all zero (or its largest magnitude
// is below kInt8InputFloor), NaN when x holds a NaN or an infinity (xq then all zero, so that every
// output becomes NaN). QuantizeInput runs VectorQuantizeInput where kVectorKernels, else
// PortableQuantizeInput; both give the same bits.
constexpr float kInt8InputFloor = 1e-30f;  // 127 / peak must stay finite
// 1.5 * 2^23: adding and subtracting it rounds a float below 2^22 in magnitude to an integer.
constexpr float kInt8Rounding = 12582912.0f;
float QuantizeInput(const float* x, int64_t k, int8_t* xq);
float PortableQuantizeInput(const float* x, int64_t k, int8_t* xq);
// sums[r] = float(sum_q w[r,q] x_q[q]) for W packed by PackPanelsInt8 and xq from QuantizeInput
// (ceil(k/4) words): the int32 sum is exact and its conversion to float rounds to nearest, so the
// vector kernels (vector_kernels.h) write the same bits.
void PortableInt8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums);
// Scratch GemvInt8 needs for an input of k values: their quantised bytes.
int64_t Int8ScratchFloats(int64_t k);
// As Gemv for W packed by PackPanelsInt8: x quantised, the products by the fastest kernel this CPU
// runs (VNNI, vector, or PortableInt8Products) written to y, then y = act(s_r s_x y + bias +
// addend) by one float32 epilogue shared by all. PortableGemvInt8 is the same with the portable
// quantisation and products; both give the same bits. scratch holds Int8ScratchFloats(k) floats.
void GemvInt8(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
              const Activation& act, float* y, float* scratch);
void PortableGemvInt8(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                      const float* addend, const Activation& act, float* y, float* scratch);

// Applies an activation in place over n floats: VectorActivation where kVectorKernels supports
// the function, else PortableActivation (Eigen, every function).
void ApplyActivation(const Activation& act, float* data, int64_t n);
void PortableActivation(const Activation& act, float* data, int64_t n);

// Evaluates a binary op with broadcasting into a contiguous output.
void ApplyBinary(BinaryFn fn, const Broadcast& b, const float* x, const float* y, float* out);

// Runs one step; values[id] points at each value's data (constants and inputs are only read).
void Execute(const Step& step, float* const* values);

// Convolution methods (ConvMethod):
// * kPositions: at most kConvByPositionsMax output positions (the 1-D history encoders): one packed
//   matrix-vector product per position. Weights packed by PackPanels group by group,
//   [groups][PackedFloats(M/g, C/g * kh * kw)].
// * kDirect (vector kernels only): stride 1, no padding, one group, at least
//   kDirectConvMinPositions positions at the input's row pitch: VectorDirectConv
//   (vector_kernels.h). Weights [ceil(M/4)][C * kh * kw][4], zero-padded.
// * kUnfold: everything else: im2col (skipped for 1x1) and Eigen's GEMM on row-major weights
//   [M, C/g * kh * kw].
constexpr int64_t kConvByPositionsMax = 16;
constexpr int64_t kDirectConvChannels = 4;
ConvMethod ChooseConv(const Window& w);
// Packs row-major weights [M, C/g * kh * kw] for the method.
std::vector<float> PackConvWeights(const float* w, const Window& win, ConvMethod method);
// Step::window_offsets: [C/g * kh * kw] input offsets of the receptive field.
std::vector<int64_t> ConvWindowOffsets(const Window& w);

// Scratch floats a step needs in the arena (0 if none).
int64_t ScratchFloats(const Step& step);

}  // namespace burrow::policy::engine::internal

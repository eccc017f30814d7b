// The int8 products with AVX-512 VNNI (vector_kernels.h, namespace avx512vnni). x86-64 only; CMake
// compiles this file with -mavx512f -mavx512vnni and kernels.cc calls it only where the CPU has
// both (CpuHasAvx512Vnni). vpdpbusd has no form in GCC's vector extensions, hence intrinsics here.

#include <cstring>

#include <immintrin.h>

#include "policy/engine/internal/kernels.h"
#include "policy/engine/internal/vector_kernels.h"

namespace burrow::policy::engine::internal::avx512vnni {
namespace {

static_assert(kPanelRows == 16, "a panel is one register of 16 int32 sums");
typedef int32_t Ints __attribute__((vector_size(64)));
typedef float Floats __attribute__((vector_size(64)));

// Four inputs x_q[4j..4j+3] in one word, each moved to x_q + 128 (its sign bit flipped): the
// unsigned bytes vpdpbusd multiplies with the signed weights.
inline uint32_t UnsignedInputs(const int8_t* xq, int64_t j) {
  uint32_t word = 0;
  std::memcpy(&word, xq + 4 * j, sizeof(word));
  return word ^ 0x80808080u;
}

// One group of kVecs panels: per word column one broadcast of its four inputs and one vpdpbusd per
// panel (16 rows x 4 columns of weights, one sequential stream for the group). vpdpbusd's latency
// exceeds its issue interval, so the columns are spread over kChains partial sums (more for narrow
// groups). The sums wrap modulo 2^32, and so do the 128 * row sums subtracted at the end: the
// difference is the exact product, which fits int32 (kInt8MaxColumns), stored as a float.
template <int kVecs>
void GroupProducts(const uint32_t* w, int64_t quads, const int8_t* xq, const uint32_t* row_sums, int64_t rows,
                   float* sums) {
  constexpr int kChains = kVecs >= 4 ? 2 : (8 + kVecs - 1) / kVecs;
  __m512i part[kChains][kVecs];
#pragma GCC unroll 16
  for (int c = 0; c < kChains; ++c) {
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) part[c][i] = _mm512_setzero_si512();
  }
  int64_t j = 0;
  for (; j + kChains <= quads; j += kChains) {
#pragma GCC unroll 16
    for (int c = 0; c < kChains; ++c) {
      const __m512i x = _mm512_set1_epi32(static_cast<int>(UnsignedInputs(xq, j + c)));
      const uint32_t* wj = w + (j + c) * kVecs * kPanelRows;
#pragma GCC unroll 16
      for (int i = 0; i < kVecs; ++i)
        part[c][i] = _mm512_dpbusd_epi32(part[c][i], x, _mm512_loadu_si512(wj + i * kPanelRows));
    }
  }
  for (; j < quads; ++j) {
    const __m512i x = _mm512_set1_epi32(static_cast<int>(UnsignedInputs(xq, j)));
    const uint32_t* wj = w + j * kVecs * kPanelRows;
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i)
      part[0][i] = _mm512_dpbusd_epi32(part[0][i], x, _mm512_loadu_si512(wj + i * kPanelRows));
  }
  float out[kVecs * kPanelRows];
#pragma GCC unroll 16
  for (int i = 0; i < kVecs; ++i) {
    __m512i sum = part[0][i];
#pragma GCC unroll 16
    for (int c = 1; c < kChains; ++c) sum = _mm512_add_epi32(sum, part[c][i]);
    sum = _mm512_sub_epi32(sum, _mm512_loadu_si512(row_sums + i * kPanelRows));
    // To float through a vector-extension conversion (rounds to nearest): GCC 12's
    // _mm512_cvtepi32_ps trips -Wuninitialized inside its own header.
    const Floats converted = __builtin_convertvector((Ints)sum, Floats);
    std::memcpy(out + i * kPanelRows, &converted, sizeof(converted));
  }
  std::memcpy(sums, out, sizeof(float) * static_cast<size_t>(rows));
}

}  // namespace

void Int8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums) {
  const int64_t quads = (k + 3) / 4;
  // PackPanelsInt8: the row sums follow the quads and the row scales.
  const uint32_t* row_sums = w + PackedQuads(n, k) + PaddedRows(n);
  ForEachPanelGroup(n, [&](auto panels, int64_t row, int64_t rows) {
    GroupProducts<decltype(panels)::value>(w + row * quads, quads, xq, row_sums + row, rows, sums + row);
  });
}

}  // namespace burrow::policy::engine::internal::avx512vnni

#pragma once
// Hand-vectorised kernels for the steps that dominate a batch-1 policy: the packed matrix-vector
// product with its bias and activation fused into the same pass, elementwise activations with a
// polynomial exp, the direct convolution and max pooling. Written once with GCC vector extensions,
// a vector being one machine register (8 floats for AVX2, 16 for AVX-512, 4 for NEON), so there is
// no intrinsic and no per-ISA copy of the source; each has a portable Eigen twin in kernels.cc
// (PortableGemv, PortableGemvBf16, PortableInt8Products, PortableActivation, the unfolded
// convolution, MaxPoolInside) that the tests compare it with
// (tests/policy/engine/vector_kernels_test.cc). The one exception is the int8 product with AVX-512
// VNNI, whose instruction has no vector-extension form (avx512vnni below).
//
// kVectorKernels says which of the two Execute() uses: these where the lanes map onto real vector
// registers with fused multiply-add (x86-64 built with AVX2 and FMA, or aarch64), the portable
// twins elsewhere (e.g. a generic x86-64 build with BURROW_ENGINE_ARCH_FLAGS=""). Both give the
// same results within float rounding; each alone is deterministic. Nothing here allocates.

#include <cstdint>

#include "policy/engine/internal/program.h"

namespace burrow::policy::engine::internal {

#if (defined(__AVX2__) && defined(__FMA__)) || defined(__aarch64__)
constexpr bool kVectorKernels = true;
#else
constexpr bool kVectorKernels = false;
#endif

// y[n] = act(W x + bias + addend) for W [n, k] packed by PackPanels (kernels.h); bias and addend
// ([n] each) may be null. Every weight is read once, in storage order.
void VectorGemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
                const Activation& act, float* y);
// The same for W packed as bf16 pairs by PackPanelsBf16 (kernels.h): half the bytes to stream,
// decoded in registers, accumulated in float32. Portable twin: PortableGemvBf16.
void VectorGemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                    const float* addend, const Activation& act, float* y);

// The products of an int8 GEMV, sums[r] = float(sum_q w[r,q] x_q[q]), for W packed by
// PackPanelsInt8 (kernels.h): each word's four weights sign-extended in int32 lanes and multiplied
// by the four inputs, exact, so the result equals PortableInt8Products' bit for bit.
void VectorInt8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums);
// QuantizeInput (kernels.h) with the portable twin's operations lane by lane: the same bits.
float VectorQuantizeInput(const float* x, int64_t k, int8_t* xq);

// Whether VectorActivation (and VectorGemv's epilogue) computes fn itself; other functions are
// handed to the portable kernel.
bool VectorSupports(UnaryFn fn);

// Applies act in place over n floats; act.fn must be one VectorSupports accepts.
void VectorActivation(const Activation& act, float* data, int64_t n);

// Direct convolution for stride 1, no padding, one group (ConvMethod::kDirect, kernels.h): the
// output is computed at the input's row pitch, so each kernel tap reads one contiguous run of the
// input and the vectors run straight across row ends; the kw - 1 columns past each row's end are
// computed into `pitched` [M, OH, W] and dropped when the rows are compacted into y [M, OH, OW]
// with bias and activation. packed is [ceil(M/4)][C * kh * kw][4] (PackConvWeights), offsets the
// receptive field's input offsets (ConvWindowOffsets); bias may be null.
// ChooseConv takes the direct method only for at least this many positions: one register block
// (three vectors) of the widest compilation for the architecture.
#if defined(__x86_64__)
constexpr int64_t kDirectConvMinPositions = 48;
#else
constexpr int64_t kDirectConvMinPositions = 12;
#endif
void VectorDirectConv(const Window& w, const float* in, const float* packed, const int64_t* offsets,
                      const float* bias, const Activation& act, float* pitched, float* y);
// Max pooling whose windows all lie inside the input with dilation 1: per output row the kh input
// rows are reduced to one, then each window's kw neighbours, then every stride-th maximum is
// stored. rows is scratch of 2 * W floats.
void VectorMaxPool(const Window& w, const float* in, float* rows, float* y);

// Positions computed at the input's pitch: from the first output to the last, (OH - 1) * W + OW.
int64_t DirectConvPositions(const Window& w);

// x86-64 only: the same kernels compiled once more for AVX-512 (16 lanes, 32 registers; CMake
// builds vector_kernels.cc a second time with -mavx512f). kernels.cc runs them where the CPU has
// AVX-512F (CpuHasAvx512), so the default AVX2 build stays correct on CPUs without it.
namespace avx512 {
void VectorGemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
                const Activation& act, float* y);
void VectorGemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                    const float* addend, const Activation& act, float* y);
void VectorInt8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums);
float VectorQuantizeInput(const float* x, int64_t k, int8_t* xq);
void VectorActivation(const Activation& act, float* data, int64_t n);
void VectorDirectConv(const Window& w, const float* in, const float* packed, const int64_t* offsets,
                      const float* bias, const Activation& act, float* pitched, float* y);
void VectorMaxPool(const Window& w, const float* in, float* rows, float* y);
}  // namespace avx512

// x86-64 only: the int8 products with AVX-512 VNNI (vector_kernels_vnni.cc, compiled with
// -mavx512vnni): vpdpbusd multiplies 64 unsigned by signed bytes and adds them in fours into 16
// int32 lanes, so the input goes in as x_q + 128 and the row sums PackPanelsInt8 stores take the
// 128 back out, modulo 2^32 like the sums themselves: the same sums as every other kernel.
// kernels.cc runs it where CpuHasAvx512Vnni().
namespace avx512vnni {
void Int8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums);
}  // namespace avx512vnni

// Whether this CPU (and its OS) runs AVX-512F code; false off x86-64.
bool CpuHasAvx512();
// Whether it also runs AVX-512 VNNI (vpdpbusd); false off x86-64.
bool CpuHasAvx512Vnni();

}  // namespace burrow::policy::engine::internal

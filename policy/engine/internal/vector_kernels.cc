#include "policy/engine/internal/vector_kernels.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "policy/engine/internal/kernels.h"

namespace burrow::policy::engine::internal {
#if defined(BURROW_VECTOR_AVX512)
namespace avx512 {
#endif
namespace {

// GCC vector extensions (also understood by Clang): arithmetic is lane-wise, a comparison gives a
// lane mask, `mask ? a : b` selects per lane. A vector is one machine register of the target this
// file is compiled for: 16 floats for AVX-512, 8 for AVX2, 4 for NEON and for plain SSE (wider
// vectors would be split by the compiler and passed differently from the target's ABI).
#if defined(__aarch64__)
constexpr int kLanes = 4;
constexpr int kRegisters = 32;
#elif defined(BURROW_VECTOR_AVX512)
constexpr int kLanes = 16;
constexpr int kRegisters = 32;
#elif defined(__AVX2__)
constexpr int kLanes = 8;
constexpr int kRegisters = 16;
#else
constexpr int kLanes = 4;
constexpr int kRegisters = 16;
#endif
typedef float Vec __attribute__((vector_size(kLanes * sizeof(float))));
typedef uint32_t Bits __attribute__((vector_size(kLanes * sizeof(float))));
typedef int32_t Ints __attribute__((vector_size(kLanes * sizeof(float))));
typedef int8_t Bytes __attribute__((vector_size(kLanes)));
static_assert(kPanelRows % kLanes == 0, "a panel is a whole number of vectors");
constexpr int kPanelVecs = static_cast<int>(kPanelRows / kLanes);

// The lane-wise helpers below must inline into the loops that call them (a call would pass
// vectors through memory); the compiler's size heuristics alone sometimes decline: always_inline.

// Lane by lane, which compilers turn into one broadcast (`Vec{} + f` would add 0 first: the sum
// differs from f for f = -0).
[[gnu::always_inline]] inline Vec Splat(float f) {
  Vec v;
  for (int i = 0; i < kLanes; ++i) v[i] = f;
  return v;
}
[[gnu::always_inline]] inline Ints SplatInt(int32_t i) {
  Ints v;
  for (int l = 0; l < kLanes; ++l) v[l] = i;
  return v;
}
[[gnu::always_inline]] inline Vec Load(const float* p) {
  Vec v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
[[gnu::always_inline]] inline void Store(float* p, const Vec& v) { std::memcpy(p, &v, sizeof(v)); }

// e^x = 2^n * (1 + m) with n integral and m = e^r - 1, r = x - n ln2 in [-ln2/2, ln2/2]. Keeping m
// apart gives expm1 without cancellation near 0. x is clamped to [-87, 88] so 2^n stays a normal
// float; the comparisons are written so that NaN passes through to the result.
struct ExpParts {
  Vec scale;  // 2^n
  Vec m;      // e^r - 1
};

[[gnu::always_inline]] inline ExpParts SplitExp(const Vec& input) {
  const Vec lo = Splat(-87.0f), hi = Splat(88.0f);
  Vec x = input < lo ? lo : input;
  x = x > hi ? hi : x;
  // Adding 1.5 * 2^23 rounds x*log2(e) to an integer held in the low mantissa bits.
  const Vec shift = Splat(12582912.0f);
  const Vec shifted = x * Splat(1.44269504088896341f) + shift;
  const Vec n = shifted - shift;
  // ln 2 in two parts (the high part has few bits, so n * high is exact): Cody-Waite reduction.
  Vec r = x - n * Splat(0.693145751953125f);
  r = r - n * Splat(1.42860682030941723e-6f);
  // Taylor series of e^r - 1 up to r^7: truncation below 1e-8 on this interval.
  Vec p = r * Splat(1.0f / 5040.0f) + Splat(1.0f / 720.0f);
  p = p * r + Splat(1.0f / 120.0f);
  p = p * r + Splat(1.0f / 24.0f);
  p = p * r + Splat(1.0f / 6.0f);
  p = p * r + Splat(0.5f);
  ExpParts e;
  e.m = p * (r * r) + r;
  // The integer n sits in the low bits of `shifted`; 2^n is (n + 127) in the exponent field.
  // (A cast between vector types of one size reinterprets the bits.)
  const Bits n_bits = (Bits)shifted - (Bits)shift;
  e.scale = (Vec)((n_bits + 127u) << 23);
  return e;
}

[[gnu::always_inline]] inline Vec Exp(const Vec& x) {
  const ExpParts e = SplitExp(x);
  return e.scale * e.m + e.scale;
}

[[gnu::always_inline]] inline Vec Expm1(const Vec& x) {
  const ExpParts e = SplitExp(x);
  return e.scale * e.m + (e.scale - Splat(1.0f));
}

// torch.nn.functional.elu: x > 0 ? x : alpha * (e^x - 1).
[[gnu::always_inline]] inline Vec Elu(const Vec& x, const Vec& alpha) {
  return x > Splat(0.0f) ? x : alpha * Expm1(x);
}

// tanh x = (e^2x - 1) / (e^2x + 1); |x| <= 9 already rounds to +-1 in float.
[[gnu::always_inline]] inline Vec Tanh(const Vec& input) {
  const Vec lo = Splat(-9.0f), hi = Splat(9.0f);
  Vec x = input < lo ? lo : input;
  x = x > hi ? hi : x;
  const Vec t = Expm1(x + x);
  return t / (t + Splat(2.0f));
}

[[gnu::always_inline]] inline Vec Sigmoid(const Vec& x) { return Splat(1.0f) / (Splat(1.0f) + Exp(-x)); }

// Calls body(f) with f the activation as a lane-wise function object, so that the switch on the
// function runs once per call and f inlines into body's loop. VectorSupports() gates the callers.
template <typename Body>
inline void WithActivation(const Activation& act, Body body) {
  const Vec alpha = Splat(act.alpha), beta = Splat(act.beta), zero = Splat(0.0f);
  switch (act.fn) {
    case UnaryFn::kIdentity:
      body([](const Vec& x) { return x; });
      break;
    case UnaryFn::kRelu:
      body([zero](const Vec& x) { return x < zero ? zero : x; });
      break;
    case UnaryFn::kLeakyRelu:
      body([zero, alpha](const Vec& x) { return x < zero ? alpha * x : x; });
      break;
    case UnaryFn::kElu:
      body([alpha](const Vec& x) { return Elu(x, alpha); });
      break;
    case UnaryFn::kSelu:
      body([alpha, beta](const Vec& x) { return beta * Elu(x, alpha); });
      break;
    case UnaryFn::kTanh:
      body([](const Vec& x) { return Tanh(x); });
      break;
    case UnaryFn::kSigmoid:
      body([](const Vec& x) { return Sigmoid(x); });
      break;
    case UnaryFn::kClip:
      body([alpha, beta](const Vec& x) {
        const Vec low = x < alpha ? alpha : x;
        return low > beta ? beta : low;
      });
      break;
    default:
      break;
  }
}

// VectorActivation's body under a name of this file alone: an unqualified VectorActivation would
// also find the other compilation's (argument-dependent lookup through Activation).
void ActivateArray(const Activation& act, float* data, int64_t n) {
  WithActivation(act, [data, n](const auto& f) {
    int64_t i = 0;
    // Four vectors per iteration give the exp polynomials independent chains to overlap.
    for (; i + 4 * kLanes <= n; i += 4 * kLanes) {
      const Vec v0 = f(Load(data + i)), v1 = f(Load(data + i + kLanes));
      const Vec v2 = f(Load(data + i + 2 * kLanes)), v3 = f(Load(data + i + 3 * kLanes));
      Store(data + i, v0);
      Store(data + i + kLanes, v1);
      Store(data + i + 2 * kLanes, v2);
      Store(data + i + 3 * kLanes, v3);
    }
    for (; i < n; i += kLanes) {
      const size_t count = static_cast<size_t>(std::min<int64_t>(kLanes, n - i));
      Vec v = Splat(0.0f);
      std::memcpy(&v, data + i, sizeof(float) * count);
      v = f(v);
      std::memcpy(data + i, &v, sizeof(float) * count);
    }
  });
}

// One group of kVecs / kPanelVecs panels: per column one broadcast of x[q] and kVecs FMAs over
// contiguous weights, the accumulators in registers, so the group is one sequential stream.
// Narrow groups (the last layer of a policy, a tail group) would wait on the FMA latency with so
// few accumulators, so they keep kChains partial sums over interleaved columns, added at the end.
template <int kVecs>
inline void GroupProduct(const float* w, int64_t k, const float* x, Vec (&acc)[kVecs]) {
  constexpr int kChains = kVecs >= 8 ? 1 : (8 + kVecs - 1) / kVecs;
  Vec part[kChains][kVecs];
#pragma GCC unroll 16
  for (int c = 0; c < kChains; ++c) {
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) part[c][i] = Splat(0.0f);
  }
  int64_t q = 0;
  for (; q + kChains <= k; q += kChains) {
#pragma GCC unroll 16
    for (int c = 0; c < kChains; ++c) {
      const float xq = x[q + c];
      const float* wq = w + (q + c) * kVecs * kLanes;
#pragma GCC unroll 16
      for (int i = 0; i < kVecs; ++i) part[c][i] += Load(wq + i * kLanes) * xq;
    }
  }
  for (; q < k; ++q) {
    const float xq = x[q];
    const float* wq = w + q * kVecs * kLanes;
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) part[0][i] += Load(wq + i * kLanes) * xq;
  }
#pragma GCC unroll 16
  for (int i = 0; i < kVecs; ++i) {
    acc[i] = part[0][i];
#pragma GCC unroll 16
    for (int c = 1; c < kChains; ++c) acc[i] += part[c][i];
  }
}

// The two weights of each lane's bf16 pair (PackPanelsBf16, kernels.h): the upper half is a float
// once its lower half is cleared, the lower half one once shifted up.
[[gnu::always_inline]] inline Vec UpperBf16(const Bits& pair) { return (Vec)(pair & 0xFFFF0000u); }
[[gnu::always_inline]] inline Vec LowerBf16(const Bits& pair) { return (Vec)(pair << 16); }
[[gnu::always_inline]] inline Bits LoadWords(const uint32_t* p) {
  Bits v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

// GroupProduct on bf16 pairs: per word column one vector load per kLanes rows feeds two FMAs (its
// upper and lower weights times x[q] and x[q + 1]), so the load stream is half that of float32 and
// the decoding adds one mask and one shift per two FMAs. Narrow groups keep an even number of
// partial sums: the upper halves go to even chains, the lower halves to odd ones.
template <int kVecs>
inline void GroupProduct(const uint32_t* w, int64_t k, const float* x, Vec (&acc)[kVecs]) {
  constexpr int kChains = kVecs >= 8 ? 1 : ((8 + kVecs - 1) / kVecs + 1) / 2 * 2;
  constexpr int kPairsPerStep = kChains == 1 ? 1 : kChains / 2;
  constexpr int kOdd = kChains == 1 ? 0 : 1;  // chain offset of the lower halves
  Vec part[kChains][kVecs];
#pragma GCC unroll 16
  for (int c = 0; c < kChains; ++c) {
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) part[c][i] = Splat(0.0f);
  }
  const int64_t pairs = k / 2;  // word columns with both halves used
  int64_t p = 0;
  for (; p + kPairsPerStep <= pairs; p += kPairsPerStep) {
#pragma GCC unroll 16
    for (int j = 0; j < kPairsPerStep; ++j) {
      const float x0 = x[2 * (p + j)], x1 = x[2 * (p + j) + 1];
      const uint32_t* wp = w + (p + j) * kVecs * kLanes;
      const int even = kChains == 1 ? 0 : 2 * j;
#pragma GCC unroll 16
      for (int i = 0; i < kVecs; ++i) {
        const Bits pair = LoadWords(wp + i * kLanes);
        part[even][i] += UpperBf16(pair) * x0;
        part[even + kOdd][i] += LowerBf16(pair) * x1;
      }
    }
  }
  for (; p < pairs; ++p) {
    const float x0 = x[2 * p], x1 = x[2 * p + 1];
    const uint32_t* wp = w + p * kVecs * kLanes;
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) {
      const Bits pair = LoadWords(wp + i * kLanes);
      part[0][i] += UpperBf16(pair) * x0;
      part[kOdd][i] += LowerBf16(pair) * x1;
    }
  }
  if (k % 2 != 0) {  // the last column, alone in the upper halves
    const float x0 = x[k - 1];
    const uint32_t* wp = w + pairs * kVecs * kLanes;
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) part[0][i] += UpperBf16(LoadWords(wp + i * kLanes)) * x0;
  }
#pragma GCC unroll 16
  for (int i = 0; i < kVecs; ++i) {
    acc[i] = part[0][i];
#pragma GCC unroll 16
    for (int c = 1; c < kChains; ++c) acc[i] += part[c][i];
  }
}

// One group of kVecs vectors of rows of the int8 products (PackPanelsInt8, kernels.h): per word
// column each lane's four weights are sign-extended by shifts (byte t: left by 24 - 8t, then
// arithmetically right by 24) and multiplied by that column's four inputs, in int32: exact. Stores
// the group's `rows` sums as floats.
template <int kVecs>
inline void Int8GroupProducts(const uint32_t* w, int64_t quads, const int8_t* xq, int64_t rows, float* sums) {
  Ints acc[kVecs];
#pragma GCC unroll 16
  for (int i = 0; i < kVecs; ++i) acc[i] = SplatInt(0);
  for (int64_t j = 0; j < quads; ++j) {
    const Ints x0 = SplatInt(xq[4 * j]), x1 = SplatInt(xq[4 * j + 1]);
    const Ints x2 = SplatInt(xq[4 * j + 2]), x3 = SplatInt(xq[4 * j + 3]);
    const uint32_t* wj = w + j * kVecs * kLanes;
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) {
      const Bits word = LoadWords(wj + i * kLanes);
      acc[i] += ((Ints)(word << 24) >> 24) * x0 + ((Ints)(word << 16) >> 24) * x1 +
                ((Ints)(word << 8) >> 24) * x2 + ((Ints)word >> 24) * x3;
    }
  }
  Vec out[kVecs];
#pragma GCC unroll 16
  for (int i = 0; i < kVecs; ++i) out[i] = __builtin_convertvector(acc[i], Vec);
  std::memcpy(sums, out, sizeof(float) * static_cast<size_t>(rows));
}

// Adds bias and addend, applies the activation and stores the group's `rows` outputs.
template <int kVecs>
inline void GroupFinish(Vec (&acc)[kVecs], int64_t rows, const float* bias, const float* addend,
                        const Activation& act, bool vector_act, float* y) {
  constexpr int64_t kRows = kVecs * kLanes;
  if (rows == kRows) {
#pragma GCC unroll 16
    for (int i = 0; i < kVecs; ++i) {
      if (bias != nullptr) acc[i] += Load(bias + i * kLanes);
      if (addend != nullptr) acc[i] += Load(addend + i * kLanes);
    }
    if (!vector_act) {
#pragma GCC unroll 16
      for (int i = 0; i < kVecs; ++i) Store(y + i * kLanes, acc[i]);
      return;
    }
    WithActivation(act, [&](const auto& f) {
#pragma GCC unroll 16
      for (int i = 0; i < kVecs; ++i) Store(y + i * kLanes, f(acc[i]));
    });
    return;
  }
  // The last group of a layer whose height is not a multiple of it: the padding rows are dropped.
  float out[kRows];
  std::memcpy(out, acc, sizeof(out));
  for (int64_t r = 0; r < rows; ++r) {
    if (bias != nullptr) out[r] += bias[r];
    if (addend != nullptr) out[r] += addend[r];
  }
  if (vector_act) ActivateArray(act, out, rows);
  std::memcpy(y, out, sizeof(float) * static_cast<size_t>(rows));
}

template <int kVecs, typename Weight>
void GroupGemv(const Weight* w, int64_t k, const float* x, int64_t rows, const float* bias,
               const float* addend, const Activation& act, bool vector_act, float* y) {
  Vec acc[kVecs];
  GroupProduct<kVecs>(w, k, x, acc);
  GroupFinish<kVecs>(acc, rows, bias, addend, act, vector_act, y);
}

// kDirectConvChannels output channels by kVecs vectors of positions of a direct convolution:
// per tap kVecs input loads and four weight broadcasts for 4 * kVecs FMAs, all in registers.
template <int kVecs>
inline void DirectConvBlock(const float* in, const int64_t* offsets, int64_t taps, const float* w,
                            Vec (&acc)[kDirectConvChannels][kVecs]) {
#pragma GCC unroll 16
  for (int j = 0; j < kDirectConvChannels; ++j) {
#pragma GCC unroll 16
    for (int v = 0; v < kVecs; ++v) acc[j][v] = Splat(0.0f);
  }
  for (int64_t t = 0; t < taps; ++t) {
    const float* src = in + offsets[t];
    Vec x[kVecs];
#pragma GCC unroll 16
    for (int v = 0; v < kVecs; ++v) x[v] = Load(src + v * kLanes);
    const float* wt = w + t * kDirectConvChannels;
#pragma GCC unroll 16
    for (int j = 0; j < kDirectConvChannels; ++j) {
      const Vec wj = Splat(wt[j]);
#pragma GCC unroll 16
      for (int v = 0; v < kVecs; ++v) acc[j][v] += x[v] * wj;
    }
  }
}

// y[n] = act(W x + bias + addend) over W's panel groups, `columns` packed elements per row (k
// floats, or ceil(k / 2) bf16 pairs).
template <typename Weight>
void PanelGroupsGemv(const Weight* w, int64_t n, int64_t k, int64_t columns, const float* x, const float* bias,
                     const float* addend, const Activation& act, float* y) {
  const bool vector_act = VectorSupports(act.fn);
  ForEachPanelGroup(n, [&](auto panels, int64_t row, int64_t rows) {
    GroupGemv<decltype(panels)::value * kPanelVecs>(w + row * columns, k, x, rows, bias ? bias + row : nullptr,
                                                    addend ? addend + row : nullptr, act, vector_act, y + row);
  });
  if (!vector_act) PortableActivation(act, y, n);
}

}  // namespace

#if !defined(BURROW_VECTOR_AVX512)
int64_t DirectConvPositions(const Window& w) { return (w.out_height - 1) * w.width + w.out_width; }

bool CpuHasAvx512() {
#if defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

bool CpuHasAvx512Vnni() {
#if defined(__x86_64__)
  return CpuHasAvx512() && __builtin_cpu_supports("avx512vnni");
#else
  return false;
#endif
}

bool VectorSupports(UnaryFn fn) {
  switch (fn) {
    case UnaryFn::kIdentity:
    case UnaryFn::kRelu:
    case UnaryFn::kLeakyRelu:
    case UnaryFn::kElu:
    case UnaryFn::kSelu:
    case UnaryFn::kTanh:
    case UnaryFn::kSigmoid:
    case UnaryFn::kClip:
      return true;
    default:
      return false;
  }
}
#endif

void VectorDirectConv(const Window& w, const float* in, const float* packed, const int64_t* offsets,
                      const float* bias, const Activation& act, float* pitched, float* y) {
  // Four channels by three vectors: 12 accumulators, 3 inputs and a broadcast fit even the 16 AVX2
  // registers, 12 FMAs in flight cover the FMA latency, and per tap 8 loads feed the 12 FMAs.
  constexpr int kVecs = 3;
  static_assert(kDirectConvChannels * kVecs + kVecs + 1 <= kRegisters, "the block fits the registers");
  constexpr int64_t kBlock = kVecs * kLanes;
  static_assert(kBlock <= kDirectConvMinPositions, "ChooseConv guarantees one block of positions");
  const int64_t taps = w.channels * w.kernel_h * w.kernel_w;
  const int64_t positions = DirectConvPositions(w);  // >= kBlock (ChooseConv)
  const int64_t plane = w.out_height * w.width;
  for (int64_t m0 = 0; m0 < w.out_channels; m0 += kDirectConvChannels) {
    const float* wq = packed + m0 * taps;
    const int64_t channels = std::min<int64_t>(kDirectConvChannels, w.out_channels - m0);
    for (int64_t p = 0; p < positions; p += kBlock) {
      // The last block ends at the last position, overlapping its predecessor (same values).
      const int64_t p0 = std::min(p, positions - kBlock);
      Vec acc[kDirectConvChannels][kVecs];
      DirectConvBlock<kVecs>(in + p0, offsets, taps, wq, acc);
      for (int64_t j = 0; j < channels; ++j) {
        for (int v = 0; v < kVecs; ++v) Store(pitched + (m0 + j) * plane + p0 + v * kLanes, acc[j][v]);
      }
    }
  }
  // Compact the rows to the output's width, adding the bias and applying the activation.
  const int64_t width = w.out_width;
  auto compact = [&](const auto& f) {
    for (int64_t m = 0; m < w.out_channels; ++m) {
      const Vec b = Splat(bias != nullptr ? bias[m] : 0.0f);
      for (int64_t r = 0; r < w.out_height; ++r) {
        const float* src = pitched + m * plane + r * w.width;
        float* dst = y + (m * w.out_height + r) * width;
        int64_t x = 0;
        for (; x + kLanes <= width; x += kLanes) Store(dst + x, f(Load(src + x) + b));
        if (x < width) {
          const size_t count = static_cast<size_t>(width - x);
          Vec v = Splat(0.0f);
          std::memcpy(&v, src + x, sizeof(float) * count);
          v = f(v + b);
          std::memcpy(dst + x, &v, sizeof(float) * count);
        }
      }
    }
  };
  if (VectorSupports(act.fn)) {
    WithActivation(act, compact);
  } else {
    compact([](const Vec& x) { return x; });
    PortableActivation(act, y, w.out_channels * w.out_height * width);
  }
}

void VectorMaxPool(const Window& w, const float* in, float* rows, float* y) {
  // std::max's order: a NaN already in the running maximum stays.
  auto max = [](const Vec& a, const Vec& b) -> Vec { return a < b ? b : a; };
  const int64_t span = (w.out_width - 1) * w.stride_w + w.kernel_w;  // input columns read
  const int64_t starts = (w.out_width - 1) * w.stride_w + 1;         // window starts needed
  float* vertical = rows;
  float* horizontal = rows + w.width;
  for (int64_t c = 0; c < w.channels; ++c) {
    for (int64_t oy = 0; oy < w.out_height; ++oy) {
      const float* top = in + (c * w.height + oy * w.stride_h) * w.width;
      int64_t x = 0;
      for (; x + kLanes <= span; x += kLanes) {
        Vec m = Load(top + x);
        for (int64_t ky = 1; ky < w.kernel_h; ++ky) m = max(m, Load(top + ky * w.width + x));
        Store(vertical + x, m);
      }
      for (; x < span; ++x) {
        float m = top[x];
        for (int64_t ky = 1; ky < w.kernel_h; ++ky) m = std::max(m, top[ky * w.width + x]);
        vertical[x] = m;
      }
      x = 0;
      for (; x + kLanes <= starts; x += kLanes) {
        Vec m = Load(vertical + x);
        for (int64_t kx = 1; kx < w.kernel_w; ++kx) m = max(m, Load(vertical + x + kx));
        Store(horizontal + x, m);
      }
      for (; x < starts; ++x) {
        float m = vertical[x];
        for (int64_t kx = 1; kx < w.kernel_w; ++kx) m = std::max(m, vertical[x + kx]);
        horizontal[x] = m;
      }
      float* out = y + (c * w.out_height + oy) * w.out_width;
      for (int64_t ox = 0; ox < w.out_width; ++ox) out[ox] = horizontal[ox * w.stride_w];
    }
  }
}

void VectorActivation(const Activation& act, float* data, int64_t n) { ActivateArray(act, data, n); }

float VectorQuantizeInput(const float* x, int64_t k, int8_t* xq) {
  std::memset(xq, 0, static_cast<size_t>((k + 3) / 4 * 4));
  const int64_t whole = k / kLanes * kLanes;
  // The vector of x from q on, zero past k.
  auto load = [x, k, whole](int64_t q) {
    if (q < whole) return Load(x + q);
    Vec v = Splat(0.0f);
    std::memcpy(&v, x + q, sizeof(float) * static_cast<size_t>(k - q));
    return v;
  };
  // The largest magnitude, and whether every value is finite (a NaN fails the comparison too), in
  // four independent chains so that the comparisons do not wait on each other.
  const Vec largest_finite = Splat(std::numeric_limits<float>::max());
  Vec peak[4] = {Splat(0.0f), Splat(0.0f), Splat(0.0f), Splat(0.0f)};
  Ints finite = SplatInt(-1);
  for (int64_t q = 0; q < k; q += kLanes) {
    const Vec magnitude = (Vec)((Bits)load(q) & 0x7FFFFFFFu);
    finite &= (Ints)(magnitude <= largest_finite);
    Vec& chain = peak[q / kLanes % 4];
    chain = magnitude > chain ? magnitude : chain;
  }
  float largest = 0.0f;
  for (int l = 0; l < kLanes; ++l) {
    if (finite[l] == 0) return std::numeric_limits<float>::quiet_NaN();
    for (const Vec& chain : peak) largest = std::max(largest, chain[l]);
  }
  if (largest < kInt8InputFloor) return 0.0f;
  // PortableQuantizeInput's operations in the same order: scale, clamp, round by addition.
  const Vec inverse = Splat(127.0f / largest), low = Splat(-127.0f), high = Splat(127.0f);
  const Vec rounding = Splat(kInt8Rounding);
  for (int64_t q = 0; q < k; q += kLanes) {
    Vec scaled = load(q) * inverse;
    scaled = scaled > high ? high : scaled;
    scaled = scaled < low ? low : scaled;
    const Ints rounded = __builtin_convertvector((scaled + rounding) - rounding, Ints);
    const Bytes bytes = __builtin_convertvector(rounded, Bytes);
    if (q < whole) {
      std::memcpy(xq + q, &bytes, sizeof(bytes));
    } else {
      std::memcpy(xq + q, &bytes, static_cast<size_t>(k - q));
    }
  }
  return largest / 127.0f;
}

void VectorInt8Products(const uint32_t* w, int64_t n, int64_t k, const int8_t* xq, float* sums) {
  const int64_t quads = (k + 3) / 4;
  ForEachPanelGroup(n, [&](auto panels, int64_t row, int64_t rows) {
    Int8GroupProducts<decltype(panels)::value * kPanelVecs>(w + row * quads, quads, xq, rows, sums + row);
  });
}

void VectorGemv(const float* w, int64_t n, int64_t k, const float* x, const float* bias, const float* addend,
                const Activation& act, float* y) {
  PanelGroupsGemv(w, n, k, k, x, bias, addend, act, y);
}

void VectorGemvBf16(const uint32_t* w, int64_t n, int64_t k, const float* x, const float* bias,
                    const float* addend, const Activation& act, float* y) {
  PanelGroupsGemv(w, n, k, (k + 1) / 2, x, bias, addend, act, y);
}

#if defined(BURROW_VECTOR_AVX512)
}  // namespace avx512
#endif
}  // namespace burrow::policy::engine::internal

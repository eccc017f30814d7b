// The hand-vectorised kernels (vector_kernels.h), every compilation of them this build has (the
// native one, and on x86-64 the AVX-512 one where the CPU runs it), against their portable Eigen
// twins and a float64 reference: packed matrix-vector products (float32 and bf16 weights) with
// fused bias, addend and activation over awkward shapes, the polynomial activations over their
// whole range, the direct and positions convolutions against the unfolded one, and max pooling;
// the bf16 rounding itself; and the int8 weights: packing, input quantisation, the integer
// products of every kernel (portable, vector, AVX-512 VNNI) against exact int64 sums, and the
// whole int8 GEMV against float64.

#include "policy/engine/internal/vector_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "policy/engine/internal/kernels.h"

namespace burrow::policy::engine::internal {
namespace {

constexpr float kSeluAlpha = 1.67326319217681884765625f;
constexpr float kSeluGamma = 1.05070102214813232421875f;

const Activation kActivations[] = {
    {UnaryFn::kIdentity, 0.0f, 0.0f},
    {UnaryFn::kRelu, 0.0f, 0.0f},
    {UnaryFn::kLeakyRelu, 0.1f, 0.0f},
    {UnaryFn::kElu, 1.0f, 0.0f},
    {UnaryFn::kElu, 0.5f, 0.0f},
    {UnaryFn::kSelu, kSeluAlpha, kSeluGamma},
    {UnaryFn::kTanh, 0.0f, 0.0f},
    {UnaryFn::kSigmoid, 0.0f, 0.0f},
    {UnaryFn::kClip, -0.5f, 0.75f},
    {UnaryFn::kSoftplus, 0.0f, 0.0f},  // not vectorised: VectorGemv hands it to the portable kernel
};

double Reference(const Activation& act, double x) {
  switch (act.fn) {
    case UnaryFn::kRelu:
      return x > 0 ? x : 0.0;
    case UnaryFn::kLeakyRelu:
      return x > 0 ? x : act.alpha * x;
    case UnaryFn::kElu:
      return x > 0 ? x : act.alpha * std::expm1(x);
    case UnaryFn::kSelu:
      return act.beta * (x > 0 ? x : act.alpha * std::expm1(x));
    case UnaryFn::kTanh:
      return std::tanh(x);
    case UnaryFn::kSigmoid:
      return 1.0 / (1.0 + std::exp(-x));
    case UnaryFn::kClip:
      return std::min<double>(std::max<double>(x, act.alpha), act.beta);
    case UnaryFn::kSoftplus:
      return std::log1p(std::exp(x));
    default:
      return x;
  }
}

// Seeded values in [-scale, scale].
std::vector<float> Seeded(size_t n, uint32_t seed, float scale) {
  std::vector<float> v(n);
  for (float& f : v) {
    seed = seed * 1664525u + 1013904223u;
    f = scale * (static_cast<float>(seed >> 8) / static_cast<float>(1u << 23) - 1.0f);
  }
  return v;
}

std::string Describe(const Activation& act, int64_t n, int64_t k) {
  return "fn " + std::to_string(static_cast<int>(act.fn)) + " alpha " + std::to_string(act.alpha) + ", n " +
         std::to_string(n) + ", k " + std::to_string(k);
}

// One compilation of the vector kernels.
struct KernelSet {
  const char* name;
  bool (*available)();
  decltype(&VectorGemv) gemv;
  decltype(&VectorGemvBf16) gemv_bf16;
  decltype(&VectorActivation) activation;
  decltype(&VectorDirectConv) direct_conv;
  decltype(&VectorMaxPool) max_pool;
};

const KernelSet kKernelSets[] = {
    {"native", [] { return true; }, &VectorGemv, &VectorGemvBf16, &VectorActivation, &VectorDirectConv,
     &VectorMaxPool},
#if defined(__x86_64__)
    {"avx512", &CpuHasAvx512, &avx512::VectorGemv, &avx512::VectorGemvBf16, &avx512::VectorActivation,
     &avx512::VectorDirectConv, &avx512::VectorMaxPool},
#endif
};

void PrintTo(const KernelSet& set, std::ostream* os) { *os << set.name; }

class VectorKernels : public ::testing::TestWithParam<KernelSet> {
 protected:
  void SetUp() override {
    if (!GetParam().available())
      GTEST_SKIP() << "this CPU does not run the " << GetParam().name << " kernels";
  }
};

template <typename Weight>
using GemvKernel = void (*)(const Weight*, int64_t, int64_t, const float*, const float*, const float*,
                            const Activation&, float*);

// One weight storage's vector and portable GEMV on `packed` (an n x k matrix) for every activation
// with and without bias and addend, against float64 on `w`, the weights as the storage holds them.
// float32 accumulation over k terms of magnitude <= 0.5 against float64: the engine's golden
// tolerance (1e-5 absolute and relative) with room to spare.
template <typename Weight>
void CheckGemv(GemvKernel<Weight> vector_gemv, GemvKernel<Weight> portable_gemv, const std::vector<Weight>& packed,
               const std::vector<float>& w, int64_t n, int64_t k) {
  const std::vector<float> x = Seeded(static_cast<size_t>(k), 7, 1.0f);
  const std::vector<float> bias = Seeded(static_cast<size_t>(n), 8, 0.3f);
  const std::vector<float> addend = Seeded(static_cast<size_t>(n), 9, 0.3f);
  for (const Activation& act : kActivations) {
    for (int extras = 0; extras < 4; ++extras) {
      const float* b = (extras & 1) ? bias.data() : nullptr;
      const float* a = (extras & 2) ? addend.data() : nullptr;
      // One guard float past the end: the padding rows of the packing must not be stored.
      std::vector<float> vec(static_cast<size_t>(n) + 1, 42.0f), port(static_cast<size_t>(n) + 1, 42.0f);
      vector_gemv(packed.data(), n, k, x.data(), b, a, act, vec.data());
      portable_gemv(packed.data(), n, k, x.data(), b, a, act, port.data());
      ASSERT_EQ(vec[n], 42.0f) << Describe(act, n, k);
      ASSERT_EQ(port[n], 42.0f) << Describe(act, n, k);
      for (int64_t r = 0; r < n; ++r) {
        double pre = (b ? b[r] : 0.0) + (a ? a[r] : 0.0);
        for (int64_t q = 0; q < k; ++q) pre += static_cast<double>(w[r * k + q]) * x[q];
        const double want = Reference(act, pre);
        const double tol = 1e-5 + 1e-5 * std::fabs(want);
        ASSERT_NEAR(vec[r], want, tol) << "vector, row " << r << ", " << Describe(act, n, k);
        ASSERT_NEAR(port[r], want, tol) << "portable, row " << r << ", " << Describe(act, n, k);
        ASSERT_NEAR(vec[r], port[r], tol) << "row " << r << ", " << Describe(act, n, k);
      }
    }
  }
}

// Row counts around the packing's vectors, 16-row panels and 64-row groups; column counts from
// one to a wide layer.
TEST_P(VectorKernels, GemvMatchesPortableKernelAndFloat64ForEveryShapeAndActivation) {
  for (int64_t n : {1, 7, 8, 12, 16, 17, 34, 48, 63, 64, 65, 100, 128, 200}) {
    for (int64_t k : {1, 3, 45, 130}) {
      const std::vector<float> w =
          Seeded(static_cast<size_t>(n * k), static_cast<uint32_t>(n * 131 + k), 0.5f);
      CheckGemv<float>(GetParam().gemv, &PortableGemv, PackPanels(w.data(), n, k), w, n, k);
    }
  }
}

// bf16 weights, compared with float64 on the rounded weights (the tolerance stays the float32 one:
// the rounding is the only approximation, and it is the reference's too). Odd column counts put
// the last column alone in the upper halves.
TEST_P(VectorKernels, GemvBf16MatchesPortableKernelAndFloat64OnTheRoundedWeights) {
  for (int64_t n : {1, 8, 17, 48, 64, 65, 130}) {
    for (int64_t k : {1, 2, 3, 45, 64, 131}) {
      std::vector<float> w = Seeded(static_cast<size_t>(n * k), static_cast<uint32_t>(n * 137 + k), 0.5f);
      const std::vector<uint32_t> packed = PackPanelsBf16(w.data(), n, k);
      ASSERT_EQ(static_cast<int64_t>(packed.size()), PackedPairs(n, k));
      for (float& f : w) f = Bf16ToFloat(RoundToBf16(f));
      CheckGemv<uint32_t>(GetParam().gemv_bf16, &PortableGemvBf16, packed, w, n, k);
    }
  }
}

TEST_P(VectorKernels, GemvIsBitIdenticalRunToRunForBothWeightStorages) {
  const int64_t n = 100, k = 77;
  const std::vector<float> w = Seeded(n * k, 3, 0.5f);
  const std::vector<float> packed = PackPanels(w.data(), n, k);
  const std::vector<uint32_t> packed_bf16 = PackPanelsBf16(w.data(), n, k);
  const std::vector<float> x = Seeded(k, 4, 1.0f);
  const Activation elu{UnaryFn::kElu, 1.0f, 0.0f};
  std::vector<float> first(n), first_bf16(n), again(n);
  GetParam().gemv(packed.data(), n, k, x.data(), nullptr, nullptr, elu, first.data());
  GetParam().gemv_bf16(packed_bf16.data(), n, k, x.data(), nullptr, nullptr, elu, first_bf16.data());
  for (int i = 0; i < 3; ++i) {
    GetParam().gemv(packed.data(), n, k, x.data(), nullptr, nullptr, elu, again.data());
    EXPECT_EQ(again, first);
    GetParam().gemv_bf16(packed_bf16.data(), n, k, x.data(), nullptr, nullptr, elu, again.data());
    EXPECT_EQ(again, first_bf16);
  }
}

uint32_t FloatBits(float f) {
  uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof(bits));
  return bits;
}

float BitsFloat(uint32_t bits) {
  float f = 0.0f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

TEST(Bf16, RoundsToNearestTiesToEven) {
  EXPECT_EQ(RoundToBf16(1.0f), 0x3F80u);
  EXPECT_EQ(RoundToBf16(-2.0f), 0xC000u);
  // 1 + 2^-8 lies halfway between 1 and 1 + 2^-7: to the even one, 1. 1 + 3 * 2^-8 lies halfway
  // between 1 + 2^-7 (odd) and 1 + 2^-6: up to the even one.
  EXPECT_EQ(RoundToBf16(BitsFloat(0x3F808000u)), 0x3F80u);
  EXPECT_EQ(RoundToBf16(BitsFloat(0x3F818000u)), 0x3F82u);
  // Just past or short of halfway: to the nearer one.
  EXPECT_EQ(RoundToBf16(BitsFloat(0x3F808001u)), 0x3F81u);
  EXPECT_EQ(RoundToBf16(BitsFloat(0x3F817FFFu)), 0x3F81u);
  // Carries into the exponent; overflows to infinity; keeps signed zeros, infinities, NaN.
  EXPECT_EQ(RoundToBf16(BitsFloat(0x3FFFFFFFu)), 0x4000u);
  EXPECT_EQ(RoundToBf16(std::numeric_limits<float>::max()), 0x7F80u);
  EXPECT_EQ(RoundToBf16(-0.0f), 0x8000u);
  EXPECT_EQ(RoundToBf16(std::numeric_limits<float>::infinity()), 0x7F80u);
  EXPECT_TRUE(std::isnan(Bf16ToFloat(RoundToBf16(std::numeric_limits<float>::quiet_NaN()))));
  // A NaN whose payload is in the low half alone must not become infinity.
  EXPECT_TRUE(std::isnan(Bf16ToFloat(RoundToBf16(BitsFloat(0x7F800001u)))));
  EXPECT_TRUE(std::isnan(Bf16ToFloat(RoundToBf16(BitsFloat(0xFF800001u)))));
}

// Over many floats: the result is one of the two bf16 neighbours, the nearer one, and within
// half a unit in the last place of 8 significant bits, 2^-8 relative, of the float (normal range).
TEST(Bf16, RoundingIsTheNearerNeighbourWithinHalfAUnit) {
  uint32_t seed = 99;
  for (int i = 0; i < 200000; ++i) {
    seed = seed * 1664525u + 1013904223u;
    const uint32_t bits = (seed & 0x807FFFFFu) | ((64u + (seed >> 24) % 128u) << 23);  // |f| in [2^-63, 2^64)
    const float f = BitsFloat(bits);
    const uint16_t h = RoundToBf16(f);
    const uint16_t below = static_cast<uint16_t>(bits >> 16);
    ASSERT_TRUE(h == below || h == below + 1) << std::hex << bits;
    const double error = std::fabs(static_cast<double>(Bf16ToFloat(h)) - f);
    const double other = std::fabs(static_cast<double>(Bf16ToFloat(h == below ? below + 1 : below)) - f);
    ASSERT_LE(error, other) << std::hex << bits;
    ASSERT_LE(error, std::ldexp(std::fabs(f), -8)) << std::hex << bits;
    ASSERT_EQ(FloatBits(Bf16ToFloat(h)) & 0xFFFFu, 0u);
  }
}

// int8 weights. The stored integers of a PackPanelsInt8 block, row-major [n][k], decoded from the
// layout kernels.h documents (groups of up to four 16-row panels; per word column of a group one
// word per row, column 4j + t in byte t), independently of every kernel.
std::vector<int32_t> DecodeInt8(const std::vector<uint32_t>& packed, int64_t n, int64_t k) {
  const int64_t quads = (k + 3) / 4, panels = (n + 15) / 16;
  std::vector<int32_t> w(static_cast<size_t>(n * k));
  for (int64_t r = 0; r < n; ++r) {
    const int64_t panel = r / 16, first = panel / 4 * 4, group_panels = std::min<int64_t>(4, panels - first);
    const uint32_t* group = packed.data() + first * 16 * quads;
    const int64_t lane = (panel - first) * 16 + r % 16;
    for (int64_t q = 0; q < k; ++q) {
      const uint32_t word = group[q / 4 * group_panels * 16 + lane];
      w[r * k + q] = static_cast<int8_t>((word >> (8 * (q % 4))) & 0xFFu);
    }
  }
  return w;
}

float Int8RowScale(const std::vector<uint32_t>& packed, int64_t n, int64_t k, int64_t r) {
  return BitsFloat(packed[static_cast<size_t>(PackedQuads(n, k) + r)]);
}

// Each weight is the nearest multiple of its row's scale max |W_r| / 127, the largest one +-127.
TEST(Int8, PackingKeepsEachWeightWithinHalfItsRowsStep) {
  for (int64_t n : {1, 17, 65}) {
    for (int64_t k : {1, 5, 131}) {
      std::vector<float> w = Seeded(static_cast<size_t>(n * k), static_cast<uint32_t>(n * 139 + k), 0.5f);
      if (n > 1) std::fill(w.begin() + k, w.begin() + 2 * k, 0.0f);  // row 1 all zero
      const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), n, k);
      ASSERT_EQ(static_cast<int64_t>(packed.size()), PackedInt8Units(n, k));
      const std::vector<int32_t> q = DecodeInt8(packed, n, k);
      for (int64_t r = 0; r < n; ++r) {
        float peak = 0.0f;
        for (int64_t c = 0; c < k; ++c) peak = std::max(peak, std::fabs(w[r * k + c]));
        const float scale = Int8RowScale(packed, n, k, r);
        ASSERT_EQ(scale, peak / 127.0f) << "row " << r;
        int32_t largest = 0;
        for (int64_t c = 0; c < k; ++c) {
          const int32_t v = q[r * k + c];
          ASSERT_LE(std::abs(v), 127);
          largest = std::max(largest, std::abs(v));
          ASSERT_LE(std::fabs(v * static_cast<double>(scale) - w[r * k + c]), 0.5 * scale * (1 + 1e-6))
              << "row " << r << " column " << c;
        }
        ASSERT_EQ(largest, peak > 0.0f ? 127 : 0) << "row " << r;
      }
    }
  }
}

TEST(Int8, RowThatIsNotFiniteGetsANaNScale) {
  std::vector<float> w = {0.5f, std::numeric_limits<float>::infinity(), 0.25f, -1.0f};
  const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), 2, 2);
  EXPECT_TRUE(std::isnan(Int8RowScale(packed, 2, 2, 0)));
  EXPECT_EQ(Int8RowScale(packed, 2, 2, 1), 1.0f / 127.0f);
}

TEST(Int8, QuantizeInputRoundsToNearestWithTiesToEvenAndPadsWithZeros) {
  const float x[] = {127.0f, -63.5f, 0.5f, 1.5f, 2.5f, -0.5f, 10.49f};
  int8_t xq[8];
  std::fill(xq, xq + 8, int8_t{99});
  EXPECT_EQ(QuantizeInput(x, 7, xq), 1.0f);
  const int8_t want[8] = {127, -64, 0, 2, 2, 0, 10, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(xq[i], want[i]) << "element " << i;
  // The largest magnitude maps to +-127 whatever the scale.
  const float y[] = {-0.003f, 0.001f};
  EXPECT_EQ(QuantizeInput(y, 2, xq), 0.003f / 127.0f);
  EXPECT_EQ(xq[0], -127);
  EXPECT_EQ(xq[1], 42);  // 0.001 / 0.003 * 127 = 42.33
}

TEST(Int8, QuantizeInputOfZeroAndOfNonFiniteVectors) {
  int8_t xq[4] = {1, 2, 3, 4};
  const float zeros[3] = {0.0f, -0.0f, 0.0f};
  EXPECT_EQ(QuantizeInput(zeros, 3, xq), 0.0f);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(xq[i], 0);
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    const float x[3] = {0.5f, bad, -0.25f};
    std::fill(xq, xq + 4, int8_t{5});
    EXPECT_TRUE(std::isnan(QuantizeInput(x, 3, xq)));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(xq[i], 0);
  }
}

using Int8Products = void (*)(const uint32_t*, int64_t, int64_t, const int8_t*, float*);
using Int8Quantize = float (*)(const float*, int64_t, int8_t*);

// One kernel of the int8 products, and the input quantisation of the same compilation (the VNNI
// file has none of its own).
struct Int8KernelSet {
  const char* name;
  bool (*available)();
  Int8Products products;
  Int8Quantize quantize;
};

const Int8KernelSet kInt8KernelSets[] = {
    {"portable", [] { return true; }, &PortableInt8Products, &PortableQuantizeInput},
    {"native", [] { return true; }, &VectorInt8Products, &VectorQuantizeInput},
#if defined(__x86_64__)
    {"avx512", &CpuHasAvx512, &avx512::VectorInt8Products, &avx512::VectorQuantizeInput},
    {"avx512vnni", &CpuHasAvx512Vnni, &avx512vnni::Int8Products, &avx512::VectorQuantizeInput},
#endif
};

void PrintTo(const Int8KernelSet& set, std::ostream* os) { *os << set.name; }

class Int8Kernels : public ::testing::TestWithParam<Int8KernelSet> {
 protected:
  void SetUp() override {
    if (!GetParam().available())
      GTEST_SKIP() << "this CPU does not run the " << GetParam().name << " kernels";
  }
};

// acc[r] = sum_q w[r,q] x_q[q] in int64 from the decoded weights.
std::vector<int64_t> ExactProducts(const std::vector<int32_t>& w, const int8_t* xq, int64_t n, int64_t k) {
  std::vector<int64_t> acc(static_cast<size_t>(n), 0);
  for (int64_t r = 0; r < n; ++r) {
    for (int64_t q = 0; q < k; ++q) acc[r] += static_cast<int64_t>(w[r * k + q]) * xq[q];
  }
  return acc;
}

// Runs the kernel with one guard element past n and checks its sums against the exact ones, as
// floats rounded to nearest.
void CheckProducts(Int8Products products, const std::vector<uint32_t>& packed, const std::vector<int32_t>& w,
                   const std::vector<int8_t>& xq, int64_t n, int64_t k) {
  std::vector<float> sums(static_cast<size_t>(n) + 1, 42.0f);
  products(packed.data(), n, k, xq.data(), sums.data());
  ASSERT_EQ(sums[n], 42.0f) << "n " << n << ", k " << k;
  const std::vector<int64_t> want = ExactProducts(w, xq.data(), n, k);
  for (int64_t r = 0; r < n; ++r)
    ASSERT_EQ(sums[r], static_cast<float>(want[r])) << "row " << r << ", n " << n << ", k " << k;
}

// Every compilation's quantisation against the portable one on the edge cases: ties, clamping at
// the largest magnitude, all zero, below the floor, NaN and infinity, at lengths around the
// vector width.
TEST_P(Int8Kernels, QuantizationEqualsPortableOnEdgeCases) {
  std::vector<std::vector<float>> inputs = {
      {127.0f, -63.5f, 0.5f, 1.5f, 2.5f, -0.5f, 10.49f},
      {-0.003f, 0.001f},
      {0.0f, -0.0f, 0.0f},
      {1e-31f, -2e-31f},
      {0.5f, std::numeric_limits<float>::quiet_NaN(), -0.25f},
      {0.5f, -0.25f, std::numeric_limits<float>::infinity()},
  };
  for (int64_t k : {1, 15, 16, 17, 33, 100}) inputs.push_back(Seeded(static_cast<size_t>(k), 31, 3.0f));
  for (const std::vector<float>& x : inputs) {
    const int64_t k = static_cast<int64_t>(x.size());
    std::vector<int8_t> got(static_cast<size_t>((k + 3) / 4 * 4), 7), want = got;
    const float got_scale = GetParam().quantize(x.data(), k, got.data());
    const float want_scale = PortableQuantizeInput(x.data(), k, want.data());
    EXPECT_EQ(FloatBits(got_scale), FloatBits(want_scale)) << "k " << k;
    EXPECT_EQ(got, want) << "k " << k;
  }
}

// Integer sums are exact, so every kernel must return the same sums as int64 arithmetic, for row
// counts around the vectors, panels and groups and column counts around the word quads; and the
// compilation's quantisation must give the portable one's bytes and scale.
TEST_P(Int8Kernels, ProductsAreExactForEveryShape) {
  for (int64_t n : {1, 7, 16, 17, 34, 48, 63, 64, 65, 130, 200}) {
    for (int64_t k : {1, 2, 3, 4, 5, 45, 64, 131, 512}) {
      const std::vector<float> w =
          Seeded(static_cast<size_t>(n * k), static_cast<uint32_t>(n * 149 + k), 0.5f);
      const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), n, k);
      const std::vector<float> x = Seeded(static_cast<size_t>(k), static_cast<uint32_t>(k + 5), 1.0f);
      std::vector<int8_t> xq(static_cast<size_t>((k + 3) / 4 * 4), 9), portable = xq;
      const float scale = GetParam().quantize(x.data(), k, xq.data());
      ASSERT_EQ(scale, PortableQuantizeInput(x.data(), k, portable.data())) << "k " << k;
      ASSERT_EQ(xq, portable) << "k " << k;
      CheckProducts(GetParam().products, packed, DecodeInt8(packed, n, k), xq, n, k);
    }
  }
}

// The extremes at the longest rows int8 accepts: every weight and input +-127, so the sums reach
// +-(2^31 - 3906) and VNNI's unsigned form (x_q + 128) wraps around 2^32 on the way.
TEST_P(Int8Kernels, ProductsAreExactAtTheLargestSums) {
  const int64_t n = 3, k = kInt8MaxColumns;
  std::vector<float> w(static_cast<size_t>(n * k));
  for (int64_t q = 0; q < k; ++q) {
    w[q] = 1.0f;                               // row 0: all +127
    w[k + q] = -1.0f;                          // row 1: all -127
    w[2 * k + q] = q % 3 == 0 ? 1.0f : -1.0f;  // row 2: mixed
  }
  const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), n, k);
  const std::vector<int32_t> decoded = DecodeInt8(packed, n, k);
  for (int sign : {1, -1}) {
    std::vector<int8_t> xq(static_cast<size_t>(k), static_cast<int8_t>(127 * sign));
    CheckProducts(GetParam().products, packed, decoded, xq, n, k);
    std::vector<float> sums(static_cast<size_t>(n));
    GetParam().products(packed.data(), n, k, xq.data(), sums.data());
    EXPECT_EQ(sums[0], sign * 2147479576.0f);  // 127 * 127 * 133144, rounded to a float
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, Int8Kernels, ::testing::ValuesIn(kInt8KernelSets),
                         [](const ::testing::TestParamInfo<Int8KernelSet>& info) {
                           return std::string(info.param.name);
                         });

// The whole int8 GEMV (quantised input, the products of the kernel this CPU runs, the float32
// epilogue) against float64 on the same quantised operands, for every activation with and without
// bias and addend; the portable products give the same output bits (only the integer part
// differs between them, and it is exact).
TEST(Int8, GemvMatchesFloat64OnTheQuantisedOperandsAndPortableBitForBit) {
  for (int64_t n : {1, 17, 64, 130}) {
    for (int64_t k : {3, 45, 512}) {
      const std::vector<float> w =
          Seeded(static_cast<size_t>(n * k), static_cast<uint32_t>(n * 151 + k), 0.5f);
      const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), n, k);
      const std::vector<int32_t> decoded = DecodeInt8(packed, n, k);
      const std::vector<float> x = Seeded(static_cast<size_t>(k), 17, 1.0f);
      std::vector<int8_t> xq(static_cast<size_t>((k + 3) / 4 * 4));
      const float x_scale = QuantizeInput(x.data(), k, xq.data());
      const std::vector<int64_t> exact = ExactProducts(decoded, xq.data(), n, k);
      const std::vector<float> bias = Seeded(static_cast<size_t>(n), 8, 0.3f);
      const std::vector<float> addend = Seeded(static_cast<size_t>(n), 9, 0.3f);
      std::vector<float> scratch(static_cast<size_t>(Int8ScratchFloats(k)));
      for (const Activation& act : kActivations) {
        for (int extras = 0; extras < 4; ++extras) {
          const float* b = (extras & 1) ? bias.data() : nullptr;
          const float* a = (extras & 2) ? addend.data() : nullptr;
          std::vector<float> got(static_cast<size_t>(n) + 1, 42.0f), port(static_cast<size_t>(n) + 1, 42.0f);
          GemvInt8(packed.data(), n, k, x.data(), b, a, act, got.data(), scratch.data());
          PortableGemvInt8(packed.data(), n, k, x.data(), b, a, act, port.data(), scratch.data());
          ASSERT_EQ(got[n], 42.0f) << Describe(act, n, k);
          ASSERT_EQ(std::memcmp(got.data(), port.data(), sizeof(float) * n), 0) << Describe(act, n, k);
          for (int64_t r = 0; r < n; ++r) {
            const double pre = static_cast<double>(Int8RowScale(packed, n, k, r)) * x_scale * exact[r] +
                               (b ? b[r] : 0.0) + (a ? a[r] : 0.0);
            const double want = Reference(act, pre);
            ASSERT_NEAR(got[r], want, 1e-5 + 1e-5 * std::fabs(want))
                << "row " << r << ", " << Describe(act, n, k);
          }
        }
      }
    }
  }
}

TEST(Int8, GemvPropagatesANaNInputAndRepeatsBitForBit) {
  const int64_t n = 100, k = 77;
  const std::vector<float> w = Seeded(n * k, 3, 0.5f);
  const std::vector<uint32_t> packed = PackPanelsInt8(w.data(), n, k);
  std::vector<float> x = Seeded(k, 4, 1.0f);
  std::vector<float> scratch(static_cast<size_t>(Int8ScratchFloats(k)));
  const Activation elu{UnaryFn::kElu, 1.0f, 0.0f};
  std::vector<float> first(n), again(n);
  GemvInt8(packed.data(), n, k, x.data(), nullptr, nullptr, elu, first.data(), scratch.data());
  for (int i = 0; i < 3; ++i) {
    GemvInt8(packed.data(), n, k, x.data(), nullptr, nullptr, elu, again.data(), scratch.data());
    EXPECT_EQ(again, first);
  }
  x[40] = std::numeric_limits<float>::quiet_NaN();
  GemvInt8(packed.data(), n, k, x.data(), nullptr, nullptr, elu, again.data(), scratch.data());
  for (int64_t r = 0; r < n; ++r) EXPECT_TRUE(std::isnan(again[r])) << "row " << r;
}

// Inputs over the range where every function's float result is a normal number, dense near 0
// (where e^x - 1 cancels) and at every length modulo the vector width.
std::vector<float> ActivationInputs() {
  std::vector<float> xs;
  for (double x = -80.0; x <= 80.0; x += 0.00731) xs.push_back(static_cast<float>(x));
  for (double e = -30.0; e < 1.5; e += 0.01) {
    xs.push_back(static_cast<float>(std::pow(10.0, e)));
    xs.push_back(static_cast<float>(-std::pow(10.0, e)));
  }
  xs.push_back(0.0f);
  xs.push_back(-0.0f);
  return xs;
}

TEST_P(VectorKernels, ActivationsMatchFloat64AndPortableKernelOverTheRange) {
  const std::vector<float> inputs = ActivationInputs();
  for (const Activation& act : kActivations) {
    if (!VectorSupports(act.fn)) continue;
    for (size_t length : {inputs.size(), size_t{1}, size_t{7}, size_t{9}, size_t{33}}) {
      std::vector<float> vec(inputs.begin(), inputs.begin() + static_cast<std::ptrdiff_t>(length));
      std::vector<float> port = vec;
      GetParam().activation(act, vec.data(), static_cast<int64_t>(length));
      PortableActivation(act, port.data(), static_cast<int64_t>(length));
      for (size_t i = 0; i < length; ++i) {
        const double want = Reference(act, inputs[i]);
        // A few float roundings: the polynomial exp is good to ~1.5e-7 relative.
        ASSERT_NEAR(vec[i], want, 5e-7 * std::fabs(want) + 1e-37)
            << "x = " << inputs[i] << ", " << Describe(act, static_cast<int64_t>(length), 0);
        // Eigen's portable ELU computes e^x - 1 directly and loses the relative accuracy near 0,
        // so the two kernels agree to the golden tolerance rather than bit for bit.
        ASSERT_NEAR(vec[i], port[i], 1e-6 * std::fabs(want) + 1e-7)
            << "x = " << inputs[i] << ", " << Describe(act, static_cast<int64_t>(length), 0);
      }
    }
  }
}

TEST_P(VectorKernels, ActivationsSaturateAtInfinityAndPropagateNaN) {
  const auto activate = GetParam().activation;
  const float inf = std::numeric_limits<float>::infinity();
  const Activation elu{UnaryFn::kElu, 0.5f, 0.0f}, tanh{UnaryFn::kTanh, 0.0f, 0.0f};
  const Activation sigmoid{UnaryFn::kSigmoid, 0.0f, 0.0f}, relu{UnaryFn::kRelu, 0.0f, 0.0f};
  float x[4] = {inf, -inf, 1e30f, -1e30f};
  activate(elu, x, 4);
  EXPECT_EQ(x[0], inf);
  EXPECT_EQ(x[1], -0.5f);
  EXPECT_EQ(x[3], -0.5f);
  float t[4] = {inf, -inf, 50.0f, -50.0f};
  activate(tanh, t, 4);
  EXPECT_EQ(t[0], 1.0f);
  EXPECT_EQ(t[1], -1.0f);
  EXPECT_EQ(t[2], 1.0f);
  EXPECT_EQ(t[3], -1.0f);
  float s[2] = {inf, -inf};
  activate(sigmoid, s, 2);
  EXPECT_EQ(s[0], 1.0f);
  EXPECT_GE(s[1], 0.0f);
  EXPECT_LT(s[1], 1e-37f);
  // A NaN must reach the policy runtime's output check, not turn into a plausible number.
  for (const Activation& act : {elu, tanh, sigmoid, relu}) {
    float nan[3] = {0.25f, std::numeric_limits<float>::quiet_NaN(), -0.25f};
    activate(act, nan, 3);
    EXPECT_TRUE(std::isnan(nan[1])) << Describe(act, 3, 0);
    EXPECT_FALSE(std::isnan(nan[0]));
    EXPECT_FALSE(std::isnan(nan[2]));
  }
}

// A convolution run through Execute() with the given method, weights packed for it.
std::vector<float> RunConv(const Window& w, ConvMethod method, const std::vector<float>& input,
                           const std::vector<float>& weights, const std::vector<float>& bias,
                           const Activation& act) {
  Step step;
  step.op = Op::kConv;
  step.window = w;
  step.conv = method;
  step.act = act;
  step.inputs = {0};
  step.outputs = {1};
  step.weight = 2;
  step.bias = 3;
  step.scratch = 4;
  if (method != ConvMethod::kUnfold) step.window_offsets = ConvWindowOffsets(w);
  std::vector<float> packed = PackConvWeights(weights.data(), w, method);
  std::vector<float> output(static_cast<size_t>(w.out_channels * w.out_height * w.out_width), NAN);
  std::vector<float> scratch(static_cast<size_t>(std::max<int64_t>(ScratchFloats(step), 1)));
  float* values[5] = {const_cast<float*>(input.data()), output.data(), packed.data(),
                      const_cast<float*>(bias.data()), scratch.data()};
  Execute(step, values);
  return output;
}

Window ConvWindow(int64_t c, int64_t m, int64_t h, int64_t wd, int64_t k, int64_t dilation, int64_t pad,
                  int64_t stride, int64_t groups) {
  Window w;
  w.channels = c;
  w.out_channels = m;
  w.height = h;
  w.width = wd;
  w.kernel_h = w.kernel_w = k;
  w.dilation_h = w.dilation_w = dilation;
  w.pad_top = w.pad_left = w.pad_bottom = w.pad_right = pad;
  w.stride_h = w.stride_w = stride;
  w.groups = groups;
  w.out_height = (h + 2 * pad - dilation * (k - 1) - 1) / stride + 1;
  w.out_width = (wd + 2 * pad - dilation * (k - 1) - 1) / stride + 1;
  return w;
}

struct ConvData {
  std::vector<float> input, weights, bias;
};

ConvData SeededConv(const Window& w) {
  const int64_t patch = w.channels / w.groups * w.kernel_h * w.kernel_w;
  return {Seeded(static_cast<size_t>(w.channels * w.height * w.width), 11, 1.0f),
          Seeded(static_cast<size_t>(w.out_channels * patch), 12, 0.5f),
          Seeded(static_cast<size_t>(w.out_channels), 13, 0.3f)};
}

void ExpectNear(const std::vector<float>& got, const std::vector<float>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_NEAR(got[i], want[i], 1e-5 + 1e-5 * std::fabs(want[i])) << "element " << i << ", " << what;
  }
}

// The direct convolution against the unfolded Eigen GEMM on the same weights.
TEST_P(VectorKernels, DirectConvMatchesUnfold) {
  const Window windows[] = {
      ConvWindow(1, 32, 20, 29, 5, 1, 0, 1, 1),  // the depth encoder's first layer, smaller
      ConvWindow(6, 7, 9, 11, 3, 1, 0, 1, 1),    // a channel quad half empty
      ConvWindow(3, 5, 10, 9, 3, 2, 0, 1, 1),    // dilation
  };
  const Activation elu{UnaryFn::kElu, 1.0f, 0.0f};
  for (const Window& w : windows) {
    ASSERT_GE(DirectConvPositions(w), kDirectConvMinPositions);
    const ConvData d = SeededConv(w);
    const std::vector<float> packed = PackConvWeights(d.weights.data(), w, ConvMethod::kDirect);
    const std::vector<int64_t> offsets = ConvWindowOffsets(w);
    std::vector<float> pitched(static_cast<size_t>(w.out_channels * w.out_height * w.width));
    std::vector<float> got(static_cast<size_t>(w.out_channels * w.out_height * w.out_width), NAN);
    GetParam().direct_conv(w, d.input.data(), packed.data(), offsets.data(), d.bias.data(), elu,
                           pitched.data(), got.data());
    ExpectNear(got, RunConv(w, ConvMethod::kUnfold, d.input, d.weights, d.bias, elu),
               std::to_string(w.channels) + "->" + std::to_string(w.out_channels) + " channels");
  }
}

// The convolution by positions (on whichever GEMV this build runs) against the unfolded one.
TEST(VectorConv, PositionsMatchUnfold) {
  const Window windows[] = {
      ConvWindow(4, 6, 5, 6, 3, 1, 1, 2, 2),  // padding, stride, groups
      ConvWindow(5, 9, 4, 4, 2, 1, 0, 1, 1),
  };
  const Activation elu{UnaryFn::kElu, 1.0f, 0.0f};
  for (const Window& w : windows) {
    ASSERT_LE(w.out_height * w.out_width, kConvByPositionsMax);
    const ConvData d = SeededConv(w);
    ExpectNear(RunConv(w, ConvMethod::kPositions, d.input, d.weights, d.bias, elu),
               RunConv(w, ConvMethod::kUnfold, d.input, d.weights, d.bias, elu),
               std::to_string(w.channels) + "->" + std::to_string(w.out_channels) + " channels");
  }
}

TEST_P(VectorKernels, MaxPoolMatchesScalarMaxima) {
  for (int64_t k : {2, 3}) {
    for (int64_t stride : {1, 2, 3}) {
      Window w;
      w.channels = w.out_channels = 3;
      w.height = 11;
      w.width = 29;
      w.kernel_h = w.kernel_w = k;
      w.stride_h = w.stride_w = stride;
      w.out_height = (w.height - k) / stride + 1;
      w.out_width = (w.width - k) / stride + 1;
      const std::vector<float> in = Seeded(static_cast<size_t>(w.channels * w.height * w.width), 21, 1.0f);
      std::vector<float> rows(static_cast<size_t>(2 * w.width)),
          y(static_cast<size_t>(w.channels * w.out_height * w.out_width));
      GetParam().max_pool(w, in.data(), rows.data(), y.data());
      for (int64_t c = 0; c < w.channels; ++c) {
        for (int64_t oy = 0; oy < w.out_height; ++oy) {
          for (int64_t ox = 0; ox < w.out_width; ++ox) {
            float want = -INFINITY;
            for (int64_t ky = 0; ky < k; ++ky) {
              for (int64_t kx = 0; kx < k; ++kx) {
                want = std::max(want, in[(c * w.height + oy * stride + ky) * w.width + ox * stride + kx]);
              }
            }
            ASSERT_EQ(y[(c * w.out_height + oy) * w.out_width + ox], want)
                << "k " << k << " stride " << stride << " at " << c << "," << oy << "," << ox;
          }
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compilations, VectorKernels, ::testing::ValuesIn(kKernelSets),
                         [](const ::testing::TestParamInfo<KernelSet>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace burrow::policy::engine::internal

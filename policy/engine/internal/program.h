#pragma once
// The compiled form of a model: a flat list of steps over numbered values, every shape static,
// every constant folded or pre-packed, every runtime buffer placed in one arena. Built once by
// the importer (onnx_import.cc), read-only afterwards; a Session executes it.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "policy/engine/internal/constant_pool.h"
#include "policy/engine/model.h"

namespace burrow::policy::engine::internal {

using Dims = std::vector<int64_t>;

// Highest tensor rank any step handles (ONNX locomotion graphs stay at <= 5).
constexpr int kMaxRank = 8;

int64_t NumElements(const Dims& dims);
std::string DimsToString(const Dims& dims);

// Append-only, with a count sentinel; the session dispatches on it in one switch.
enum class Op {
  kGemm,         // Y[m,n] = A[m,k] * W[n,k]^T + bias[n], then activation
  kMatMul,       // batched runtime x runtime (or batched constant) matrix product
  kBinary,       // broadcasting elementwise a (op) b
  kUnary,        // elementwise activation or math function
  kConv,         // 1-D / 2-D convolution (ConvMethod), bias and activation fused
  kMaxPool,      // 1-D / 2-D max pooling, activation fused
  kAveragePool,  // 1-D / 2-D average pooling, activation fused
  kGlobalAveragePool,
  kChannelAffine,  // y = x * scale[c] + shift[c] (BatchNormalization not folded into a Conv)
  kCopy,           // strided copies: Transpose, Slice, Concat, Split, Gather, Expand
  kReduce,         // ReduceMean / ReduceSum / ReduceMax / ReduceL2 over static axes
  kSoftmax,        // softmax over the middle of [outer, n, inner]
  kGru,            // forward GRU over all steps of the sequence
  kLstm,           // forward LSTM over all steps of the sequence
  kCount
};

enum class UnaryFn {
  kIdentity,
  kRelu,
  kLeakyRelu,
  kElu,
  kSelu,
  kTanh,
  kSigmoid,
  kSoftplus,
  kClip,
  kExp,
  kSqrt,
  kNeg,
  kAbs,
  kPowScalar,
  kCount
};

// An elementwise function with its parameters (alpha/beta meaning depends on fn:
// LeakyRelu/Elu alpha; Selu alpha, gamma=beta; Clip min=alpha, max=beta; Pow exponent=alpha).
struct Activation {
  UnaryFn fn = UnaryFn::kIdentity;
  float alpha = 0.0f;
  float beta = 0.0f;
};

enum class BinaryFn { kAdd, kSub, kMul, kDiv, kPow, kCount };

// How a convolution runs, chosen from its geometry by ChooseConv (kernels.h), which also says how
// its weights are packed.
enum class ConvMethod { kUnfold, kPositions, kDirect, kCount };

enum class ReduceFn { kMean, kSum, kMax, kL2, kCount };

// dst[dst_offset + sum_i idx_i * dst_strides[i]] = src[src_offset + sum_i idx_i * src_strides[i]]
// for every index idx within shape. Strides are in elements; a src stride of 0 broadcasts.
struct StridedCopy {
  int src = -1;  // value id
  int dst = -1;  // value id
  int64_t src_offset = 0;
  int64_t dst_offset = 0;
  int rank = 0;
  int64_t shape[kMaxRank] = {};
  int64_t src_strides[kMaxRank] = {};
  int64_t dst_strides[kMaxRank] = {};
};

// Output index space of a broadcasting binary op with the stride of each operand per output dim.
struct Broadcast {
  int rank = 0;
  int64_t shape[kMaxRank] = {};
  int64_t a_strides[kMaxRank] = {};
  int64_t b_strides[kMaxRank] = {};
};

// Geometry of a 2-D convolution or pooling window (1-D ops use height 1).
struct Window {
  int64_t channels = 0, height = 0, width = 0;  // input C x H x W
  int64_t out_channels = 0, out_height = 0, out_width = 0;
  int64_t kernel_h = 1, kernel_w = 1;
  int64_t stride_h = 1, stride_w = 1;
  int64_t pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
  int64_t dilation_h = 1, dilation_w = 1;
  int64_t groups = 1;
  bool count_include_pad = false;
};

struct Step {
  Op op = Op::kCount;
  std::string node_name;     // the ONNX node (first node, for fused steps)
  std::string op_type;       // its ONNX op type
  std::vector<int> inputs;   // value ids (-1 for an absent optional input)
  std::vector<int> outputs;  // value ids (-1 for an output nobody reads)
  int scratch = -1;          // arena value for temporaries, or -1

  Activation act;       // applied last (kUnary: the function itself)
  int weight = -1;      // constant value id of pre-packed weights (Gemm, Conv, Rnn W)
  int recurrence = -1;  // constant value id of Rnn R, [gates*hidden, hidden]
  int bias = -1;        // constant value id of a bias, or -1
  // kGemm, kGru, kLstm: how weight and recurrence are stored (LoadOptions::weights, model.h): float
  // panels (PackPanels), bf16 pairs (PackPanelsBf16) or int8 quads (PackPanelsInt8, kernels.h).
  WeightPrecision weights = WeightPrecision::kFloat32;

  // kGemm: m x k times (n x k)^T. kMatMul: per batch item, a_offsets/b_offsets index A/B.
  // kUnary, kBinary, kReduce: m is the output element count; kSoftmax: n is the softmax length.
  int64_t m = 0, n = 0, k = 0;
  std::vector<int64_t> a_offsets, b_offsets;

  BinaryFn binary = BinaryFn::kAdd;
  Broadcast broadcast;

  Window window;
  ConvMethod conv = ConvMethod::kUnfold;
  // kConv by positions or direct: per receptive-field element, in the weights' order (channel,
  // kernel row, kernel column), its input offset from the window's top-left corner.
  std::vector<int64_t> window_offsets;

  std::vector<StridedCopy> copies;
  bool fill = false;  // kCopy: set all m output elements to act.alpha first (Pad)

  ReduceFn reduce = ReduceFn::kSum;
  Dims reduce_in_dims;       // input shape
  Dims reduce_out_strides;   // per input dim, output stride (0 on reduced axes)
  int64_t reduce_count = 1;  // elements folded into each output

  int64_t outer = 1, inner = 1;  // kSoftmax over [outer, n, inner]; kChannelAffine [outer=C, inner]

  // kGru / kLstm: X [seq, batch, input] -> Y [seq, 1, batch, hidden], Y_h, (Y_c).
  int64_t seq = 0, batch = 0, input_size = 0, hidden = 0;
  bool linear_before_reset = false;
};

enum class Storage { kArena, kInput, kConstant, kNone };

struct ValueSlot {
  std::string name;
  Dims dims;
  Storage storage = Storage::kNone;
  // Offset in floats into the arena, in 4-byte units (a float or a packed word) into the constant
  // pool, or the graph input number.
  int64_t index = 0;
};

struct Program {
  std::vector<ValueSlot> values;
  ConstantPool constants;  // pre-packed weights (floats or packed words) and other float constants
  std::vector<Step> steps;
  std::vector<int> inputs;               // value id per graph input
  std::vector<int> outputs;              // value id per graph output
  std::vector<std::string> input_names;  // as in the ONNX graph
  std::vector<std::string> output_names;
  int64_t arena_floats = 0;

  // Facts for `burrow-infer inspect`.
  int64_t opset = 0;
  std::map<std::string, int> op_histogram;  // ONNX op type -> node count
  std::vector<std::string> fusions;         // e.g. "Gemm+Elu at /actor/Gemm"
  int64_t macs = 0;
  int64_t parameters = 0;
  WeightPrecision weight_precision = WeightPrecision::kFloat32;
};

}  // namespace burrow::policy::engine::internal

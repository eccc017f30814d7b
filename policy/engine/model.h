#pragma once
// burrow's inference engine, loading side.
//
// Memory model: Model::Load parses an ONNX file (as torch.onnx.export writes it, opsets 11-17),
// fixes every shape for batch 1, folds constants and shape arithmetic, fuses bias and activation
// into the producing Gemm/MatMul/Conv, folds BatchNormalization into Conv, pre-packs weights, and
// plans one arena for all intermediate tensors by liveness. The Model is immutable afterwards; each
// Session (session.h) owns one arena of arena_bytes() and runs the model with no allocation.

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace burrow::policy::engine {

namespace internal {
struct Program;
}

// Any reason a model cannot be loaded: unreadable or corrupt file, unsupported op, attribute or
// dtype, shape mismatch. The message names the node and op type where one is involved.
class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How the weight matrices of the matrix-vector products (Gemm, MatMul with a constant B, GRU and
// LSTM W and R) are stored. Everything else (biases, normalisation, convolution weights, other
// constants) is float32 either way, and so is all arithmetic.
enum class WeightPrecision {
  kFloat32,  // exact: the default
  // Opt-in: rounded to bfloat16 at load (8 significant bits: relative error <= 2^-8 per weight),
  // half the bytes to stream per run; accuracy in docs/engine.md, "Reduced-precision weights".
  kBfloat16,
  // Opt-in: int8 with one float32 scale per output row (symmetric, max |w| -> 127), a quarter of the
  // bytes. Each product's input vector is quantised to int8 per call (one scale, max |x| -> 127),
  // the product accumulated exactly in int32 and scaled back to float32; biases, activations and
  // gates stay float32. A step whose products have more than kInt8MaxColumns inputs could overflow
  // int32 and stays float32. Accuracy in docs/engine.md, "Reduced-precision weights".
  kInt8,
};

// Widest int8 product: 127 * 127 * kInt8MaxColumns < 2^31, so its int32 sums are exact.
constexpr int64_t kInt8MaxColumns = 133144;

struct LoadOptions {
  WeightPrecision weights = WeightPrecision::kFloat32;
};

struct TensorInfo {
  std::string name;
  std::vector<int64_t> shape;  // static, batch fixed to 1
  int64_t size = 0;            // number of floats
};

class Model {
 public:
  // Loads and compiles an ONNX file; throws LoadError. Not real-time.
  static Model Load(const std::string& path, const LoadOptions& options = {});
  // Same, from the serialized bytes of an ONNX ModelProto; throws LoadError. Not real-time.
  static Model FromBytes(const std::string& bytes, const LoadOptions& options = {});

  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  const std::vector<TensorInfo>& inputs() const { return inputs_; }
  const std::vector<TensorInfo>& outputs() const { return outputs_; }
  // Index into inputs()/outputs() for a name, or -1.
  int InputIndex(const std::string& name) const;
  int OutputIndex(const std::string& name) const;

  int64_t arena_bytes() const;
  int64_t opset() const;
  int64_t macs() const;        // multiply-accumulates per run
  int64_t parameters() const;  // float parameters after folding (before packing copies)
  WeightPrecision weight_precision() const;
  // Bytes of all constants as stored (packed weights with their padding rows, biases): what a run
  // streams through the caches.
  int64_t weight_bytes() const;
  const std::map<std::string, int>& op_histogram() const;  // ONNX op type -> node count
  const std::vector<std::string>& fusions() const;         // e.g. "Gemm+Elu at /actor/Gemm"
  int step_count() const;                                  // kernels executed per run

  const internal::Program& program() const { return *program_; }

 private:
  explicit Model(std::unique_ptr<internal::Program> program);

  std::unique_ptr<internal::Program> program_;
  std::vector<TensorInfo> inputs_;
  std::vector<TensorInfo> outputs_;
};

}  // namespace burrow::policy::engine

#pragma once
// ONNX models built in C++ for the engine's unit tests (no Python needed): a small graph builder
// and a few fixed models whose weights come from a seeded generator.

#include <cstdint>
#include <string>
#include <vector>

#include <onnx/onnx_pb.h>

namespace burrow::policy::engine::test_models {

class GraphBuilder {
 public:
  explicit GraphBuilder(int64_t opset = 13);

  // A float graph input; a dim of -1 is left dynamic (named "batch").
  void Input(const std::string& name, const std::vector<int64_t>& dims);
  void Output(const std::string& name);
  void Initializer(const std::string& name, const std::vector<int64_t>& dims, const std::vector<float>& data);
  void IntInitializer(const std::string& name, const std::vector<int64_t>& data);
  // A float initializer with seeded uniform values in [-scale, scale].
  void RandomInitializer(const std::string& name, const std::vector<int64_t>& dims, float scale = 0.5f);
  onnx::NodeProto& Node(const std::string& op, const std::vector<std::string>& inputs,
                        const std::vector<std::string>& outputs, const std::string& name = "");

  onnx::ModelProto& model() { return model_; }
  std::string Bytes() const;

 private:
  onnx::ModelProto model_;
  uint32_t seed_ = 12345;
};

void SetInt(onnx::NodeProto& node, const std::string& name, int64_t value);
void SetInts(onnx::NodeProto& node, const std::string& name, const std::vector<int64_t>& values);
void SetFloat(onnx::NodeProto& node, const std::string& name, float value);
void SetString(onnx::NodeProto& node, const std::string& name, const std::string& value);

// x[1,4] -> Gemm(W[3,4], b, transB) -> Relu -> y[1,3] with fixed, hand-checkable weights.
std::string TinyGemmReluModel();

// One model touching every kernel family: Gemm at batch 1 and 3, runtime MatMul, Conv 2-D with
// im2col and a 1-D Conv, pooling, BatchNormalization, Concat, Slice, Transpose, Softmax,
// ReduceMean, broadcasting binary ops, GRU and LSTM with explicit state, Pad, Expand and folded
// shape arithmetic. Inputs "x" [1,3,20,20], "seq" [4,1,6], "h0" [1,1,8], "c0" [1,1,8], "rows" [3,5];
// outputs "y" [1,6], "gru_h", "lstm_c", "expanded" [2,24].
std::string KitchenSinkModel();

}  // namespace burrow::policy::engine::test_models

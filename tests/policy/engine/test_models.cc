#include "tests/policy/engine/test_models.h"

namespace burrow::policy::engine::test_models {

GraphBuilder::GraphBuilder(int64_t opset) {
  model_.set_ir_version(7);
  auto* op = model_.add_opset_import();
  op->set_domain("");
  op->set_version(opset);
  model_.mutable_graph()->set_name("test");
}

void GraphBuilder::Input(const std::string& name, const std::vector<int64_t>& dims) {
  auto* in = model_.mutable_graph()->add_input();
  in->set_name(name);
  auto* tensor = in->mutable_type()->mutable_tensor_type();
  tensor->set_elem_type(onnx::TensorProto_DataType_FLOAT);
  for (int64_t d : dims) {
    auto* dim = tensor->mutable_shape()->add_dim();
    if (d < 0) {
      dim->set_dim_param("batch");
    } else {
      dim->set_dim_value(d);
    }
  }
}

void GraphBuilder::Output(const std::string& name) {
  auto* out = model_.mutable_graph()->add_output();
  out->set_name(name);
  out->mutable_type()->mutable_tensor_type()->set_elem_type(onnx::TensorProto_DataType_FLOAT);
}

void GraphBuilder::Initializer(const std::string& name, const std::vector<int64_t>& dims,
                               const std::vector<float>& data) {
  auto* t = model_.mutable_graph()->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto_DataType_FLOAT);
  for (int64_t d : dims) t->add_dims(d);
  for (float f : data) t->add_float_data(f);
}

void GraphBuilder::IntInitializer(const std::string& name, const std::vector<int64_t>& data) {
  auto* t = model_.mutable_graph()->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto_DataType_INT64);
  t->add_dims(static_cast<int64_t>(data.size()));
  for (int64_t i : data) t->add_int64_data(i);
}

void GraphBuilder::RandomInitializer(const std::string& name, const std::vector<int64_t>& dims, float scale) {
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  std::vector<float> data(n);
  for (float& f : data) {
    seed_ = seed_ * 1664525u + 1013904223u;  // LCG: reproducible without <random> distributions
    f = scale * (static_cast<float>(seed_ >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f);
  }
  Initializer(name, dims, data);
}

onnx::NodeProto& GraphBuilder::Node(const std::string& op, const std::vector<std::string>& inputs,
                                    const std::vector<std::string>& outputs, const std::string& name) {
  auto* node = model_.mutable_graph()->add_node();
  node->set_op_type(op);
  node->set_name(name.empty() ? op + "_" + std::to_string(model_.graph().node_size()) : name);
  for (const auto& i : inputs) node->add_input(i);
  for (const auto& o : outputs) node->add_output(o);
  return *node;
}

std::string GraphBuilder::Bytes() const { return model_.SerializeAsString(); }

void SetInt(onnx::NodeProto& node, const std::string& name, int64_t value) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto_AttributeType_INT);
  a->set_i(value);
}

void SetInts(onnx::NodeProto& node, const std::string& name, const std::vector<int64_t>& values) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto_AttributeType_INTS);
  for (int64_t v : values) a->add_ints(v);
}

void SetFloat(onnx::NodeProto& node, const std::string& name, float value) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto_AttributeType_FLOAT);
  a->set_f(value);
}

void SetString(onnx::NodeProto& node, const std::string& name, const std::string& value) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto_AttributeType_STRING);
  a->set_s(value);
}

std::string TinyGemmReluModel() {
  GraphBuilder g;
  g.Input("x", {-1, 4});
  g.Initializer("W", {3, 4}, {1, 0, 0, 0, 0, 1, 1, 0, -1, -1, -1, -1});
  g.Initializer("b", {3}, {0.5f, -0.5f, 0.25f});
  SetInt(g.Node("Gemm", {"x", "W", "b"}, {"h"}, "fc"), "transB", 1);
  g.Node("Relu", {"h"}, {"y"}, "act");
  g.Output("y");
  return g.Bytes();
}

std::string KitchenSinkModel() {
  GraphBuilder g(14);
  g.Input("x", {1, 3, 20, 20});
  g.Input("seq", {4, 1, 6});
  g.Input("h0", {1, 1, 8});
  g.Input("c0", {1, 1, 8});
  g.Input("rows", {3, 5});

  // Image path: Conv 3x3 (im2col + tiled GEMM) -> BatchNorm -> Relu -> MaxPool -> AvgPool -> Flatten.
  g.RandomInitializer("conv_w", {16, 3, 3, 3});
  g.RandomInitializer("conv_b", {16});
  auto& conv = g.Node("Conv", {"x", "conv_w", "conv_b"}, {"c1"}, "conv");
  SetInts(conv, "pads", {1, 1, 1, 1});
  for (const char* name : {"bn_scale", "bn_bias", "bn_mean"}) g.RandomInitializer(name, {16});
  g.Initializer("bn_var", {16}, std::vector<float>(16, 0.8f));
  g.Node("BatchNormalization", {"c1", "bn_scale", "bn_bias", "bn_mean", "bn_var"}, {"c2"}, "bn");
  g.Node("Relu", {"c2"}, {"c3"}, "relu");
  auto& pool = g.Node("MaxPool", {"c3"}, {"p1"}, "maxpool");
  SetInts(pool, "kernel_shape", {2, 2});
  SetInts(pool, "strides", {2, 2});
  auto& avg = g.Node("AveragePool", {"p1"}, {"p2"}, "avgpool");
  SetInts(avg, "kernel_shape", {3, 3});
  SetInts(avg, "strides", {2, 2});
  SetInts(avg, "pads", {1, 1, 1, 1});
  g.Node("GlobalAveragePool", {"p2"}, {"gap"}, "gap");
  SetInt(g.Node("Flatten", {"gap"}, {"image_features"}, "flatten"), "axis", 1);

  // 1-D Conv on the image rows.
  g.IntInitializer("row_shape", {1, 3, 400});
  g.Node("Reshape", {"x", "row_shape"}, {"x1d"}, "reshape");
  g.RandomInitializer("conv1d_w", {4, 3, 5});
  auto& conv1d = g.Node("Conv", {"x1d", "conv1d_w"}, {"r1"}, "conv1d");
  SetInts(conv1d, "strides", {3});
  g.Node("Elu", {"r1"}, {"r2"}, "elu");
  auto& mean = g.Node("ReduceMean", {"r2"}, {"r3"}, "mean");
  SetInts(mean, "axes", {2});
  SetInt(mean, "keepdims", 0);

  // Recurrent path: GRU and LSTM with explicit state.
  g.RandomInitializer("gru_w", {1, 24, 6});
  g.RandomInitializer("gru_r", {1, 24, 8});
  g.RandomInitializer("gru_b", {1, 48});
  auto& gru = g.Node("GRU", {"seq", "gru_w", "gru_r", "gru_b", "", "h0"}, {"gru_y", "gru_h"}, "gru");
  SetInt(gru, "hidden_size", 8);
  SetInt(gru, "linear_before_reset", 1);
  g.RandomInitializer("lstm_w", {1, 32, 6});
  g.RandomInitializer("lstm_r", {1, 32, 8});
  g.RandomInitializer("lstm_b", {1, 64});
  auto& lstm =
      g.Node("LSTM", {"seq", "lstm_w", "lstm_r", "lstm_b", "", "h0", "c0"}, {"", "lstm_h", "lstm_c"}, "lstm");
  SetInt(lstm, "hidden_size", 8);
  g.IntInitializer("state_shape", {1, 8});
  g.Node("Reshape", {"gru_h", "state_shape"}, {"gru_flat"}, "gru_flat");
  g.Node("Reshape", {"lstm_h", "state_shape"}, {"lstm_flat"}, "lstm_flat");

  // Matrix path: Gemm at batch 3, runtime MatMul, Transpose, Slice, Softmax, broadcasting Mul.
  g.RandomInitializer("rows_w", {7, 5});
  SetInt(g.Node("Gemm", {"rows", "rows_w"}, {"m1"}, "rows_gemm"), "transB", 1);
  auto& tr = g.Node("Transpose", {"rows"}, {"rows_t"}, "transpose");
  SetInts(tr, "perm", {1, 0});
  g.Node("MatMul", {"rows_t", "m1"}, {"m2"}, "matmul");  // [5,3] x [3,7]
  g.IntInitializer("starts", {1});
  g.IntInitializer("ends", {INT64_MAX});
  g.IntInitializer("axes", {0});
  g.Node("Slice", {"m2", "starts", "ends", "axes"}, {"m3"}, "slice");  // [4,7]
  SetInt(g.Node("Softmax", {"m3"}, {"m4"}, "softmax"), "axis", -1);
  g.RandomInitializer("scale", {7});
  g.Node("Mul", {"m4", "scale"}, {"m5"}, "mul");
  g.IntInitializer("flat_shape", {1, 28});
  g.Node("Reshape", {"m5", "flat_shape"}, {"m6"}, "m_flat");

  auto& cat =
      g.Node("Concat", {"image_features", "r3", "gru_flat", "lstm_flat", "m6"}, {"features"}, "concat");
  SetInt(cat, "axis", 1);
  g.RandomInitializer("head_w", {64, 6});
  g.RandomInitializer("head_b", {6});
  g.Node("MatMul", {"features", "head_w"}, {"head_mm"}, "head");
  g.Node("Add", {"head_mm", "head_b"}, {"head_add"}, "head_bias");
  g.Node("Tanh", {"head_add"}, {"y"}, "head_tanh");
  // Shape arithmetic folded at load, Pad and Expand: rows [3,5] -> pad to [3,8] -> flatten via a
  // computed shape -> expand to [2,24].
  g.IntInitializer("pads", {0, 1, 0, 2});
  g.Node("Pad", {"rows", "pads"}, {"padded"}, "pad");
  g.Node("Shape", {"padded"}, {"padded_shape"}, "shape");
  g.IntInitializer("zero", {0});
  g.Node("Gather", {"padded_shape", "zero"}, {"padded_rows"}, "gather");
  g.Node("Div", {"padded_rows", "padded_rows"}, {"one"}, "div");  // integer arithmetic: [1]
  g.IntInitializer("minus_one", {-1});
  auto& target = g.Node("Concat", {"one", "minus_one"}, {"flat_target"}, "target");
  SetInt(target, "axis", 0);
  g.Node("Reshape", {"padded", "flat_target"}, {"padded_flat"}, "padded_flat");
  g.IntInitializer("expand_shape", {2, 24});
  g.Node("Expand", {"padded_flat", "expand_shape"}, {"expanded"}, "expand");

  g.Output("y");
  g.Output("gru_h");
  g.Output("lstm_c");
  g.Output("expanded");
  return g.Bytes();
}

}  // namespace burrow::policy::engine::test_models

// Loading: shapes, folding, fusion, arena planning, and load errors that name node and op.

#include "policy/engine/model.h"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/policy/engine/test_models.h"
#include "tests/support/thrown_message.h"

namespace burrow::policy::engine {
namespace {

using ::burrow::test_support::ThrownMessage;
using test_models::GraphBuilder;
using test_models::SetInt;
using test_models::SetString;

std::string LoadErrorOf(const std::string& bytes) {
  return ThrownMessage<LoadError>([&] { Model::FromBytes(bytes); });
}

TEST(Model, ReportsStaticShapesWithDynamicBatchFixedToOne) {
  const Model model = Model::FromBytes(test_models::TinyGemmReluModel());
  ASSERT_EQ(model.inputs().size(), 1u);
  EXPECT_EQ(model.inputs()[0].name, "x");
  EXPECT_EQ(model.inputs()[0].shape, (std::vector<int64_t>{1, 4}));
  EXPECT_EQ(model.inputs()[0].size, 4);
  ASSERT_EQ(model.outputs().size(), 1u);
  EXPECT_EQ(model.outputs()[0].shape, (std::vector<int64_t>{1, 3}));
  EXPECT_EQ(model.macs(), 12);
  EXPECT_EQ(model.parameters(), 15);
  EXPECT_EQ(model.op_histogram().at("Gemm"), 1);
  EXPECT_EQ(model.op_histogram().at("Relu"), 1);
}

TEST(Model, FusesActivationIntoGemm) {
  const Model model = Model::FromBytes(test_models::TinyGemmReluModel());
  EXPECT_EQ(model.step_count(), 1);
  ASSERT_EQ(model.fusions().size(), 1u);
  EXPECT_EQ(model.fusions()[0], "Gemm+Relu at fc");
}

TEST(Model, FoldsShapeArithmeticAway) {
  // y = Reshape(x, Concat(Gather(Shape(x), 0), [-1])): all shape work happens at load.
  GraphBuilder g;
  g.Input("x", {-1, 3, 4});
  g.Node("Shape", {"x"}, {"shape"});
  g.IntInitializer("zero", {0});
  g.Node("Gather", {"shape", "zero"}, {"batch"});
  g.IntInitializer("minus_one", {-1});
  SetInt(g.Node("Concat", {"batch", "minus_one"}, {"target"}), "axis", 0);
  g.Node("Reshape", {"x", "target"}, {"flat"});
  g.Node("Sigmoid", {"flat"}, {"y"});
  g.Output("y");
  const Model model = Model::FromBytes(g.Bytes());
  EXPECT_EQ(model.outputs()[0].shape, (std::vector<int64_t>{1, 12}));
  EXPECT_EQ(model.step_count(), 1);  // only the Sigmoid runs
}

TEST(Model, ArenaReusesBuffersOfDeadTensors) {
  // Ten chained elementwise ops on 1000 floats need two live buffers at a time, not ten.
  GraphBuilder g;
  g.Input("x", {1, 1000});
  std::string prev = "x";
  for (int i = 0; i < 10; ++i) {
    const std::string next = i == 9 ? "y" : "t" + std::to_string(i);
    g.Node(i % 2 ? "Tanh" : "Sigmoid", {prev}, {next});
    prev = next;
  }
  g.Output("y");
  const Model model = Model::FromBytes(g.Bytes());
  EXPECT_EQ(model.step_count(), 10);
  EXPECT_LE(model.arena_bytes(), 2 * 1008 * 4);
  EXPECT_GE(model.arena_bytes(), 2 * 1000 * 4);
}

TEST(Model, UnsupportedOpNamesNodeAndOpType) {
  GraphBuilder g;
  g.Input("x", {1, 4});
  g.Node("HardSwish", {"x"}, {"y"}, "mystery_node");
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("node 'mystery_node' (HardSwish)"), std::string::npos) << error;
  EXPECT_NE(error.find("not supported"), std::string::npos) << error;
}

TEST(Model, UnknownAttributeIsAnError) {
  GraphBuilder g;
  g.Input("x", {1, 4});
  SetInt(g.Node("Relu", {"x"}, {"y"}, "act"), "fancy_mode", 1);
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("node 'act' (Relu): attribute 'fancy_mode' is not supported"), std::string::npos)
      << error;
}

TEST(Model, UnsupportedAttributeValueIsAnError) {
  GraphBuilder g;
  g.Input("x", {1, 1, 8, 8});
  g.RandomInitializer("w", {2, 1, 3, 3});
  SetString(g.Node("Conv", {"x", "w"}, {"y"}, "conv"), "auto_pad", "SAME_UPPER");
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("node 'conv' (Conv): auto_pad=SAME_UPPER is not supported"), std::string::npos)
      << error;
}

TEST(Model, UnsupportedDtypeIsAnError) {
  GraphBuilder g;
  g.Input("x", {1, 2});
  auto* t = g.model().mutable_graph()->add_initializer();
  t->set_name("half");
  t->set_data_type(onnx::TensorProto_DataType_FLOAT16);
  t->add_dims(2);
  t->set_raw_data(std::string(4, '\0'));
  g.Node("Add", {"x", "half"}, {"y"}, "add");
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("tensor 'half' has data type 10"), std::string::npos) << error;
}

TEST(Model, ShapeMismatchNamesTheNode) {
  GraphBuilder g;
  g.Input("x", {1, 5});
  g.RandomInitializer("W", {3, 4});
  SetInt(g.Node("Gemm", {"x", "W"}, {"y"}, "fc"), "transB", 1);
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("node 'fc' (Gemm): A [1,5] and B [3,4] do not multiply"), std::string::npos) << error;
}

TEST(Model, InitializerWithWrongElementCountIsAnError) {
  GraphBuilder g;
  g.Input("x", {1, 4});
  g.Initializer("b", {4}, {1.0f, 2.0f});
  g.Node("Add", {"x", "b"}, {"y"});
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("tensor 'b' holds 2 elements, shape [4] needs 4"), std::string::npos) << error;
}

TEST(Model, UnknownInputNameIsAnError) {
  GraphBuilder g;
  g.Input("x", {1, 4});
  g.Node("Add", {"x", "nowhere"}, {"y"}, "add");
  g.Output("y");
  const std::string error = LoadErrorOf(g.Bytes());
  EXPECT_NE(error.find("node 'add' (Add): input 'nowhere' is not produced"), std::string::npos) << error;
}

TEST(Model, GarbageBytesAreALoadError) {
  EXPECT_THROW(Model::FromBytes("this is not an ONNX file at all"), LoadError);
  EXPECT_THROW(Model::FromBytes(""), LoadError);
}

TEST(Model, MissingFileIsALoadError) {
  const std::string message = ThrownMessage<LoadError>([] { Model::Load("/nonexistent/model.onnx"); });
  EXPECT_NE(message.find("/nonexistent/model.onnx"), std::string::npos) << message;
}

TEST(Model, LoadsFromFile) {
  const std::string path = std::string(BURROW_BINARY_DIR) + "/model_test_tiny.onnx";
  std::ofstream(path, std::ios::binary) << test_models::TinyGemmReluModel();
  EXPECT_EQ(Model::Load(path).outputs()[0].size, 3);
}

}  // namespace
}  // namespace burrow::policy::engine

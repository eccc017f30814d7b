// Running: binding by name, results, determinism, and no heap allocation per run, with float32
// and with the opt-in bf16 and int8 weights.

#include "policy/engine/session.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/policy/engine/test_models.h"
#include "tests/support/thrown_message.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy::engine {
namespace {

using ::burrow::test_support::ThrownMessage;

struct Buffers {
  std::vector<std::vector<float>> inputs, outputs;
};

// Binds seeded inputs and zeroed outputs for every tensor of the model.
Buffers BindAll(const Model& model, Session& session) {
  Buffers b;
  float value = 0.1f;
  for (const TensorInfo& info : model.inputs()) {
    std::vector<float> data(info.size);
    for (float& f : data) {
      value = std::fmod(value * 7.3f + 0.37f, 2.0f) - 1.0f;
      f = value;
    }
    b.inputs.push_back(std::move(data));
  }
  for (const TensorInfo& info : model.outputs()) b.outputs.emplace_back(info.size, 0.0f);
  for (size_t i = 0; i < b.inputs.size(); ++i)
    session.BindInput(model.inputs()[i].name, {b.inputs[i].data(), b.inputs[i].size()});
  for (size_t i = 0; i < b.outputs.size(); ++i)
    session.BindOutput(model.outputs()[i].name, {b.outputs[i].data(), b.outputs[i].size()});
  return b;
}

TEST(Session, ComputesGemmWithFusedRelu) {
  const Model model = Model::FromBytes(test_models::TinyGemmReluModel());
  Session session(model);
  const float x[4] = {1.0f, 2.0f, 3.0f, 4.0f};
  float y[3] = {-9.0f, -9.0f, -9.0f};
  session.BindInput("x", {x, 4});
  session.BindOutput("y", {y, 3});
  ASSERT_EQ(session.Run(), RunStatus::kOk);
  EXPECT_FLOAT_EQ(y[0], 1.5f);  // x0 + 0.5
  EXPECT_FLOAT_EQ(y[1], 4.5f);  // x1 + x2 - 0.5
  EXPECT_FLOAT_EQ(y[2], 0.0f);  // relu(-10 + 0.25)
}

TEST(Session, RunWithoutBindingsReportsWhatIsMissing) {
  const Model model = Model::FromBytes(test_models::TinyGemmReluModel());
  Session session(model);
  EXPECT_EQ(session.Run(), RunStatus::kUnboundInput);
  const float x[4] = {};
  session.BindInput("x", {x, 4});
  EXPECT_EQ(session.Run(), RunStatus::kUnboundOutput);
}

TEST(Session, BindingRejectsUnknownNamesAndWrongSizes) {
  const Model model = Model::FromBytes(test_models::TinyGemmReluModel());
  Session session(model);
  float buffer[8] = {};
  const std::string unknown = ThrownMessage<std::invalid_argument>([&] {
    session.BindInput("obs", {buffer, 4});
  });
  EXPECT_NE(unknown.find("'obs'"), std::string::npos) << unknown;
  const std::string wrong_size = ThrownMessage<std::invalid_argument>([&] {
    session.BindOutput("y", {buffer, 8});
  });
  EXPECT_NE(wrong_size.find("output 'y' needs 3 floats, got 8"), std::string::npos) << wrong_size;
}

TEST(Session, KitchenSinkModelRunsAndKeepsStateOutputsFinite) {
  const Model model = Model::FromBytes(test_models::KitchenSinkModel());
  Session session(model);
  Buffers b = BindAll(model, session);
  ASSERT_EQ(session.Run(), RunStatus::kOk);
  for (const auto& out : b.outputs) {
    for (float f : out) ASSERT_TRUE(std::isfinite(f));
  }
  // tanh output within (-1, 1) and not all zero: the head really ran.
  float sum_abs = 0.0f;
  for (float f : b.outputs[0]) {
    EXPECT_LT(std::fabs(f), 1.0f);
    sum_abs += std::fabs(f);
  }
  EXPECT_GT(sum_abs, 0.0f);
}

TEST(Session, RepeatedRunsAreBitIdenticalAcrossRunsAndSessions) {
  const Model model = Model::FromBytes(test_models::KitchenSinkModel());
  Session first(model);
  Buffers a = BindAll(model, first);
  ASSERT_EQ(first.Run(), RunStatus::kOk);
  const auto reference = a.outputs;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(first.Run(), RunStatus::kOk);
    EXPECT_EQ(a.outputs, reference);
  }
  Session second(model);
  Buffers b = BindAll(model, second);
  ASSERT_EQ(second.Run(), RunStatus::kOk);
  EXPECT_EQ(b.outputs, reference);
}

TEST(Session, RunDoesNotAllocate) {
  const Model model = Model::FromBytes(test_models::KitchenSinkModel());
  Session session(model);
  Buffers b = BindAll(model, session);
  ASSERT_EQ(session.Run(), RunStatus::kOk);  // warm-up outside the window
  // The counter itself must see allocations, or a zero below would prove nothing.
  ASSERT_TRUE(tools::AllocationCounter::Works());
  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) session.Run();
  EXPECT_EQ(counter.count(), 0);
}

// One run of a fresh session of the model on BindAll's inputs.
std::vector<std::vector<float>> RunOnce(const Model& model) {
  Session session(model);
  Buffers b = BindAll(model, session);
  EXPECT_EQ(session.Run(), RunStatus::kOk);
  return b.outputs;
}

LoadOptions WithWeights(WeightPrecision weights) {
  LoadOptions options;
  options.weights = weights;
  return options;
}

// The default is float32, stored as before: the same bytes and the same results as asking for it.
TEST(Session, DefaultLoadStoresFloat32Weights) {
  const std::string bytes = test_models::KitchenSinkModel();
  const Model by_default = Model::FromBytes(bytes);
  const Model explicit_fp32 = Model::FromBytes(bytes, WithWeights(WeightPrecision::kFloat32));
  EXPECT_EQ(by_default.weight_precision(), WeightPrecision::kFloat32);
  EXPECT_EQ(by_default.weight_bytes(), explicit_fp32.weight_bytes());
  EXPECT_EQ(RunOnce(by_default), RunOnce(explicit_fp32));
}

// Reduced-precision weights on the model with every kernel family (Gemm at batch 1 and 3, GRU,
// LSTM, the rest float32): fewer bytes, results near the float32 ones but not equal (the option took
// effect), bit-identical run to run and session to session, no allocation.
void CheckReducedPrecisionWeights(WeightPrecision weights, double tolerance) {
  const std::string bytes = test_models::KitchenSinkModel();
  const Model fp32_model = Model::FromBytes(bytes);
  const Model model = Model::FromBytes(bytes, WithWeights(weights));
  EXPECT_EQ(model.weight_precision(), weights);
  EXPECT_LT(model.weight_bytes(), fp32_model.weight_bytes());
  const auto exact = RunOnce(fp32_model);
  const auto reference = RunOnce(model);
  ASSERT_EQ(reference.size(), exact.size());
  bool any_differs = false;
  for (size_t i = 0; i < reference.size(); ++i) {
    for (size_t j = 0; j < reference[i].size(); ++j) {
      EXPECT_NEAR(reference[i][j], exact[i][j], tolerance) << "output " << i << " element " << j;
      any_differs |= reference[i][j] != exact[i][j];
    }
  }
  EXPECT_TRUE(any_differs);

  Session session(model);
  Buffers b = BindAll(model, session);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(session.Run(), RunStatus::kOk);
    EXPECT_EQ(b.outputs, reference);
  }
  ASSERT_TRUE(tools::AllocationCounter::Works());
  tools::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) session.Run();
  EXPECT_EQ(counter.count(), 0);
}

// Weights of up to 0.5 in magnitude rounded by up to 2^-8 relative: a few layers deep, well under
// 2^-5.
TEST(Session, Bf16WeightsRunDeterministicallyWithoutAllocating) {
  CheckReducedPrecisionWeights(WeightPrecision::kBfloat16, 1.0 / 32);
}

// int8: each weight moves by up to half its row's step (max |w_r| / 254), each product's input by
// up to max |x| / 254, a few layers deep: 2^-4 (measured: at most 1.1e-2; bf16 6.2e-3).
TEST(Session, Int8WeightsRunDeterministicallyWithoutAllocating) {
  CheckReducedPrecisionWeights(WeightPrecision::kInt8, 1.0 / 16);
}

// x [1, k] -> Gemm(W [1, k], transB) -> y [1, 1] with seeded weights.
std::string WideGemmModel(int64_t k) {
  test_models::GraphBuilder g;
  g.Input("x", {1, k});
  g.RandomInitializer("W", {1, k});
  test_models::SetInt(g.Node("Gemm", {"x", "W"}, {"y"}, "wide"), "transB", 1);
  g.Output("y");
  return g.Bytes();
}

// int8 sums over more than kInt8MaxColumns inputs could overflow int32: such a product keeps its
// float32 weights (the same bytes and the same result as a float32 load); at the limit it is int8.
TEST(Session, Int8KeepsFloat32ForProductsTooWideForInt32Sums) {
  for (const int64_t k : {kInt8MaxColumns, kInt8MaxColumns + 1}) {
    const std::string bytes = WideGemmModel(k);
    const Model fp32_model = Model::FromBytes(bytes);
    const Model model = Model::FromBytes(bytes, WithWeights(WeightPrecision::kInt8));
    EXPECT_EQ(model.weight_precision(), WeightPrecision::kInt8);
    const auto exact = RunOnce(fp32_model), got = RunOnce(model);
    if (k > kInt8MaxColumns) {
      EXPECT_EQ(model.weight_bytes(), fp32_model.weight_bytes());
      EXPECT_EQ(got, exact);
    } else {
      EXPECT_LT(model.weight_bytes(), fp32_model.weight_bytes() / 3);
      EXPECT_NE(got, exact);
    }
  }
}

}  // namespace
}  // namespace burrow::policy::engine

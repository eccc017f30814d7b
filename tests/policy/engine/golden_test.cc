// Golden numerics: every per-op model and network family built by make_golden_models.py (PyTorch,
// float64 references) must be reproduced by the engine within the tolerance stated per case, and
// the rl_sar TorchScript policies exported to ONNX must reproduce golden_vectors.json. Each golden
// model is also run repeatedly to check bit-identical results and zero heap allocation.

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "policy/engine/model.h"
#include "policy/engine/session.h"
#include "tools/allocation_counter/allocation_counter.h"

namespace burrow::policy::engine {
namespace {

const std::string kGoldenDir = BURROW_BINARY_DIR "/golden/engine/";
const std::string kRlSarDir = BURROW_SOURCE_DIR "/../shared/reference/pretrained_policies/rl_sar/";

struct GoldenCase {
  const char* name;
  double rel_tol;  // |engine - reference| <= abs_tol + rel_tol * |reference|
  double abs_tol;
};

// 1e-5 / 1e-5 everywhere: float32 kernels against float64 references.
constexpr GoldenCase kCases[] = {
    {"trivial_add", 1e-5, 1e-5},
    {"gemm_odd", 1e-5, 1e-5},
    {"gemm_rows", 1e-5, 1e-5},
    {"matmul_add_3d", 1e-5, 1e-5},
    {"matmul_runtime", 1e-5, 1e-5},
    {"binary_broadcast", 1e-5, 1e-5},
    {"pow_scalar", 1e-5, 1e-5},
    {"activations", 1e-5, 1e-5},
    {"clip_opset11", 1e-5, 1e-5},
    {"conv2d_awkward", 1e-5, 1e-5},
    {"conv2d_groups", 1e-5, 1e-5},
    {"conv2d_depthwise_relu", 1e-5, 1e-5},
    {"conv2d_pointwise", 1e-5, 1e-5},
    {"conv1d_stride", 1e-5, 1e-5},
    {"conv_batchnorm_elu", 1e-5, 1e-5},
    {"batchnorm_alone", 1e-5, 1e-5},
    {"maxpool2d_pad", 1e-5, 1e-5},
    {"maxpool2d_ceil", 1e-5, 1e-5},
    {"avgpool2d_include_pad", 1e-5, 1e-5},
    {"avgpool2d_exclude_pad", 1e-5, 1e-5},
    {"pool1d", 1e-5, 1e-5},
    {"global_average_pool", 1e-5, 1e-5},
    {"shape_arithmetic", 1e-5, 1e-5},
    {"squeeze_unsqueeze_opset11", 1e-5, 1e-5},
    {"squeeze_unsqueeze_opset13", 1e-5, 1e-5},
    {"transpose_permute", 1e-5, 1e-5},
    {"concat_split", 1e-5, 1e-5},
    {"chunk_opset17", 1e-5, 1e-5},
    {"slice_variants", 1e-5, 1e-5},
    {"gather_index", 1e-5, 1e-5},
    {"expand", 1e-5, 1e-5},
    {"reductions", 1e-5, 1e-5},
    {"reduce_keepdims_opset11", 1e-5, 1e-5},
    {"normalize", 1e-5, 1e-5},
    {"softmax_last", 1e-5, 1e-5},
    {"softmax_axis1_opset11", 1e-5, 1e-5},
    {"gru_multistep", 1e-5, 1e-5},
    {"lstm_multistep", 1e-5, 1e-5},
    {"gru_reset_before", 1e-5, 1e-5},
    {"family_a_blind_mlp", 1e-5, 1e-5},
    {"family_b_history_mlp", 1e-5, 1e-5},
    {"family_c_depth_encoder", 1e-5, 1e-5},
    {"family_d_recurrent_head", 1e-5, 1e-5},
    {"family_e_history_actor", 1e-5, 1e-5},
    {"gemm_tail_elu", 1e-5, 1e-5},
    {"conv2d_positions_padded_bn", 1e-5, 1e-5},
    {"conv2d_direct_dilated_bn", 1e-5, 1e-5},
    {"maxpool2d_inside_relu", 1e-5, 1e-5},
};

// Test names show the case name instead of the struct's bytes.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(file);
}

const nlohmann::json& Manifest() {
  static const nlohmann::json manifest = ReadJson(kGoldenDir + "manifest.json");
  return manifest;
}

// Largest violation of the tolerance, as a message, or "" when everything is within it.
std::string CompareWithin(const std::vector<float>& got, const std::vector<double>& want, double rel_tol,
                          double abs_tol) {
  if (got.size() != want.size())
    return "size " + std::to_string(got.size()) + " != " + std::to_string(want.size());
  double worst = 0.0;
  size_t worst_index = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double excess = std::fabs(got[i] - want[i]) - (abs_tol + rel_tol * std::fabs(want[i]));
    if (!(excess <= worst)) {  // also catches NaN
      worst = std::isnan(excess) ? INFINITY : excess;
      worst_index = i;
    }
  }
  if (worst <= 0.0) return "";
  return "element " + std::to_string(worst_index) + ": got " + std::to_string(got[worst_index]) + ", want " +
         std::to_string(want[worst_index]);
}

class GoldenTest : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenTest, MatchesPyTorch) {
  const GoldenCase& param = GetParam();
  const nlohmann::json* found = nullptr;
  for (const auto& c : Manifest().at("cases")) {
    if (c.at("name") == param.name) found = &c;
  }
  ASSERT_NE(found, nullptr) << param.name << " missing from the generated manifest";
  const nlohmann::json& golden = *found;

  Model model = Model::Load(kGoldenDir + golden.at("model").get<std::string>());
  Session session(model);
  ASSERT_EQ(golden.at("inputs").size(), model.inputs().size());
  std::vector<std::vector<float>> inputs;
  for (const TensorInfo& info : model.inputs()) {
    const auto& tensor = golden.at("inputs").at(info.name);
    EXPECT_EQ(tensor.at("shape").get<std::vector<int64_t>>(), info.shape) << info.name;
    inputs.push_back(tensor.at("data").get<std::vector<float>>());
    session.BindInput(info.name, {inputs.back().data(), inputs.back().size()});
  }
  std::vector<std::vector<float>> outputs;
  for (const TensorInfo& info : model.outputs()) outputs.emplace_back(info.size, NAN);
  for (size_t i = 0; i < outputs.size(); ++i) {
    session.BindOutput(static_cast<int>(i), {outputs[i].data(), outputs[i].size()});
  }
  ASSERT_EQ(session.Run(), RunStatus::kOk);

  for (size_t i = 0; i < outputs.size(); ++i) {
    const TensorInfo& info = model.outputs()[i];
    const auto& want = golden.at("outputs").at(info.name);
    EXPECT_EQ(want.at("shape").get<std::vector<int64_t>>(), info.shape) << info.name;
    EXPECT_EQ(
        CompareWithin(outputs[i], want.at("data").get<std::vector<double>>(), param.rel_tol, param.abs_tol),
        "")
        << param.name << " output " << info.name;
  }

  // Deterministic: a second run gives bit-identical outputs.
  std::vector<std::vector<float>> first = outputs;
  ASSERT_EQ(session.Run(), RunStatus::kOk);
  EXPECT_EQ(first, outputs);

  // And allocation-free.
  ASSERT_TRUE(tools::AllocationCounter::Works());
  tools::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) session.Run();
  EXPECT_EQ(counter.count(), 0);
}

INSTANTIATE_TEST_SUITE_P(Engine, GoldenTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) {
                           return std::string(info.param.name);
                         });

// The loader fuzz test's mutations, on graphs as torch exports them (shape arithmetic to fold,
// GRU, Pad, Expand): every mutant is a LoadError or a model that runs.
TEST(GoldenModelsMutated, AreRejectedOrRun) {
  std::mt19937 rng(4);
  for (const char* name : {"shape_arithmetic", "expand", "normalize", "avgpool2d_include_pad",
                           "gru_multistep", "family_e_history_actor"}) {
    std::ifstream file(kGoldenDir + name + ".onnx", std::ios::binary);
    ASSERT_TRUE(file) << name;
    const std::string original((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    for (int iteration = 0; iteration < 300; ++iteration) {
      std::string bytes = original;
      for (int e = 0; e < 1 + static_cast<int>(rng() % 4); ++e) {
        bytes[rng() % bytes.size()] = static_cast<char>(rng());
      }
      std::unique_ptr<Model> model;
      try {
        model = std::make_unique<Model>(Model::FromBytes(bytes));
      } catch (const LoadError&) {
        continue;
      }
      Session session(*model);
      std::vector<std::vector<float>> buffers;
      for (const TensorInfo& info : model->inputs()) {
        buffers.emplace_back(info.size, 0.25f);
        session.BindInput(info.name, {buffers.back().data(), buffers.back().size()});
      }
      for (const TensorInfo& info : model->outputs()) {
        buffers.emplace_back(info.size, 0.0f);
        session.BindOutput(info.name, {buffers.back().data(), buffers.back().size()});
      }
      EXPECT_EQ(session.Run(), RunStatus::kOk) << name;
    }
  }
}

// rl_sar policies: exported from TorchScript at test time, compared against vectors computed
// independently from the published weights (golden_vectors.json, |diff| < 1e-4 expected).
void CheckRlSarPolicy(const std::string& policy_file, const std::string& onnx_name) {
  const std::string vectors = kRlSarDir + "golden_vectors.json";
  if (!std::ifstream(vectors)) GTEST_SKIP() << "rl_sar reference policies absent (" << vectors << ")";
  Model model = Model::Load(kGoldenDir + onnx_name);
  ASSERT_EQ(model.inputs().size(), 1u);
  ASSERT_EQ(model.outputs().size(), 1u);
  Session session(model);
  int checked = 0;
  const nlohmann::json golden = ReadJson(vectors);
  for (const auto& c : golden.at("cases")) {
    if (c.at("policy") != policy_file) continue;
    std::vector<float> input = c.at("input").get<std::vector<float>>();
    std::vector<double> want = c.at("output").get<std::vector<double>>();
    std::vector<float> output(model.outputs()[0].size, NAN);
    session.BindInput(0, {input.data(), input.size()});
    session.BindOutput(0, {output.data(), output.size()});
    ASSERT_EQ(session.Run(), RunStatus::kOk);
    EXPECT_EQ(CompareWithin(output, want, 1e-4, 1e-4), "") << c.at("name");
    ++checked;
  }
  EXPECT_GT(checked, 0) << "no vectors for " << policy_file;
}

TEST(RlSarGolden, RobotLabPolicyMatchesReferenceVectors) {
  CheckRlSarPolicy("policy/go2/robot_lab/policy.pt", "rl_sar_robot_lab.onnx");
}

TEST(RlSarGolden, HimLocoPolicyMatchesReferenceVectors) {
  CheckRlSarPolicy("policy/go2/himloco/himloco.pt", "rl_sar_himloco.onnx");
}

}  // namespace
}  // namespace burrow::policy::engine

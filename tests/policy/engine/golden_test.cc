// Golden numerics: every per-op model and network family built by make_golden_models.py (PyTorch,
// float64 references) must be reproduced by the engine within the tolerance stated per case, and
// the rl_sar TorchScript policies exported to ONNX must reproduce golden_vectors.json. Each golden
// model is also run repeatedly to check bit-identical results and zero heap allocation. The same
// cases loaded with bf16 weights (WeightPrecision::kBfloat16) are checked against references with
// the weights rounded alike, and the network families against the float32 references within the
// bf16 tolerance derived below; loaded with int8 weights (WeightPrecision::kInt8), every case
// against the float32 references within the int8 tolerance derived below, and the recurrent head
// over a 50-step rollout against the float32 engine.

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

// A reference a golden run is compared with: a key of the manifest case ("outputs", the float64
// run of the module as exported; "outputs_bf16", the same with the bf16-stored weights rounded).
struct Reference {
  const char* key;
  double rel_tol;
  double abs_tol;
};

// Loads a golden case with the options, runs it on the case's inputs, compares every output with
// each reference, then checks that a second run is bit-identical and that runs allocate nothing.
void CheckGoldenCase(const std::string& name, const LoadOptions& options,
                     std::initializer_list<Reference> references) {
  const nlohmann::json* found = nullptr;
  for (const auto& c : Manifest().at("cases")) {
    if (c.at("name") == name) found = &c;
  }
  ASSERT_NE(found, nullptr) << name << " missing from the generated manifest";
  const nlohmann::json& golden = *found;

  Model model = Model::Load(kGoldenDir + golden.at("model").get<std::string>(), options);
  ASSERT_EQ(model.weight_precision(), options.weights);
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

  for (const Reference& reference : references) {
    for (size_t i = 0; i < outputs.size(); ++i) {
      const TensorInfo& info = model.outputs()[i];
      const auto& want = golden.at(reference.key).at(info.name);
      EXPECT_EQ(want.at("shape").get<std::vector<int64_t>>(), info.shape) << info.name;
      EXPECT_EQ(CompareWithin(outputs[i], want.at("data").get<std::vector<double>>(), reference.rel_tol,
                              reference.abs_tol),
                "")
          << name << " output " << info.name << " against " << reference.key;
    }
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

LoadOptions WithWeights(WeightPrecision weights) {
  LoadOptions options;
  options.weights = weights;
  return options;
}

std::string CaseName(const ::testing::TestParamInfo<GoldenCase>& info) { return info.param.name; }

class GoldenTest : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenTest, MatchesPyTorch) {
  const GoldenCase& param = GetParam();
  CheckGoldenCase(param.name, LoadOptions{}, {{"outputs", param.rel_tol, param.abs_tol}});
}

INSTANTIATE_TEST_SUITE_P(Engine, GoldenTest, ::testing::ValuesIn(kCases), CaseName);

// bf16 weights, every case: against the reference whose bf16-stored weights (every Linear weight,
// GRU/LSTM W and R) were rounded to bfloat16 by make_golden_models.py's own round-to-nearest-even
// (checked there against PyTorch's), at the case's float32 tolerance. Rounding is then the
// engine's exactly and the arithmetic float32; a wrong rounding (truncating moves a weight by up to
// 2^-8 relative, ~1e-4 at the outputs), a decoding slip or a weight left in float32 (the two
// references differ by up to 1.2e-3) fails. Measured: at most 4.8e-7 off.
class GoldenBf16Test : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenBf16Test, MatchesPyTorchWithRoundedWeights) {
  const GoldenCase& param = GetParam();
  CheckGoldenCase(param.name, WithWeights(WeightPrecision::kBfloat16),
                  {{"outputs_bf16", param.rel_tol, param.abs_tol}});
}

INSTANTIATE_TEST_SUITE_P(Engine, GoldenBf16Test, ::testing::ValuesIn(kCases), CaseName);

// bf16 weights against the exact float32 model, the network families (a)-(e). bfloat16 keeps 8
// significant bits, so each stored weight is w (1 + d) with |d| <= 2^-8, and one layer's output
// moves by sum_i d_i w_i x_i. The d_i behave as independent and uniform (std 2^-8 / sqrt 3): a
// standard deviation of 2^-8 / sqrt 3 * ||w o x||_2, and with PyTorch's default init (w uniform in
// +-1/sqrt(fan_in), so ||w o x||_2 ~ rms(x) / sqrt 3) 2^-8 / 3 * rms(x) = 1.3e-3 * rms(x) per
// layer. Over five layers with gains ~1 the errors add in quadrature: 2.9e-3 * rms(x), at most
// 1.5e-3 for these networks' activations (rms(x) <= 0.5), and the largest of up to 546 outputs
// lies within ~3.5 of those: 5e-3 absolute asserted (plus 5e-3 relative for outputs above 1).
// Measured on these families: at most 7.1e-4, rms 2-3.3e-4 (float32 weights: ~1e-6).
constexpr double kBf16Tolerance = 5e-3;

const GoldenCase kFamilies[] = {
    {"family_a_blind_mlp", kBf16Tolerance, kBf16Tolerance},
    {"family_b_history_mlp", kBf16Tolerance, kBf16Tolerance},
    {"family_c_depth_encoder", kBf16Tolerance, kBf16Tolerance},
    {"family_d_recurrent_head", kBf16Tolerance, kBf16Tolerance},
    {"family_e_history_actor", kBf16Tolerance, kBf16Tolerance},
};

class GoldenBf16FamilyTest : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenBf16FamilyTest, StaysWithinBf16ToleranceOfFloat32Model) {
  const GoldenCase& param = GetParam();
  CheckGoldenCase(param.name, WithWeights(WeightPrecision::kBfloat16), {{"outputs", param.rel_tol, param.abs_tol}});
}

INSTANTIATE_TEST_SUITE_P(Engine, GoldenBf16FamilyTest, ::testing::ValuesIn(kFamilies), CaseName);

// int8 weights (WeightPrecision::kInt8) against the exact float32 model, every case (the network
// families (a)-(e) included): each weight moves by up to half its row's step max |w_r| / 127, and
// each product's input by up to half of max |x| / 127, quantised per call. With PyTorch's default
// init (w uniform in +-1/sqrt(fan_in)) a layer's output then moves by rms(x) / (127 sqrt 12)
// = 2.3e-3 rms(x) (weights) and max |x| / (127 sqrt 36) = 1.3e-3 max |x| (inputs), about
// 5e-3 rms(x) per layer with max |x| ~ 3.5 rms(x). Over up to five layers in quadrature, with
// rms(x) <= 0.5, that is ~5e-3 standard deviation at most, and the largest of up to 546 outputs
// lies within ~3.5 of those: 2e-2 absolute asserted (plus 2e-2 relative for outputs above 1).
// Measured: the families at most 3.5e-3 off (rms 0.6-1.3e-3; bf16: 7.1e-4), the per-op cases at
// most 4.9e-3; float32 weights: ~1e-6. A layout or scaling slip moves outputs by ~0.1 or more.
constexpr double kInt8Tolerance = 2e-2;

class GoldenInt8Test : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenInt8Test, StaysWithinInt8ToleranceOfFloat32Model) {
  CheckGoldenCase(GetParam().name, WithWeights(WeightPrecision::kInt8),
                  {{"outputs", kInt8Tolerance, kInt8Tolerance}});
}

INSTANTIATE_TEST_SUITE_P(Engine, GoldenInt8Test, ::testing::ValuesIn(kCases), CaseName);

// The recurrent head (d) rolled out for 50 steps, its state fed back, with int8 and with float32
// weights side by side on the same fresh observations each step (uniform in [-1, 1], like the
// golden inputs), starting from a zero state: the int8 errors must not build up through the
// recurrence (each step's GRU input carries the previous step's error). Measured: the state's error
// levels off at 1.2-1.5e-3 after five steps (the state itself at ~0.5), the actions' at 1.5-2.9e-3.
// Asserted: the single-step tolerance on every step, and a state that really moves (else a
// rollout that ignored the recurrence would pass trivially).
TEST(GoldenInt8Rollout, RecurrentHeadStaysNearFloat32Over50Steps) {
  const std::string path = kGoldenDir + "family_d_recurrent_head.onnx";
  const Model fp32_model = Model::Load(path);
  const Model int8_model = Model::Load(path, WithWeights(WeightPrecision::kInt8));
  Session fp32(fp32_model), int8(int8_model);
  std::vector<float> latent(32), proprio(53);
  std::vector<float> h_fp32(512, 0.0f), h_int8(512, 0.0f), hn_fp32(512), hn_int8(512);
  std::vector<float> actions_fp32(34), actions_int8(34);
  for (Session* s : {&fp32, &int8}) {
    s->BindInput("latent", {latent.data(), latent.size()});
    s->BindInput("proprio", {proprio.data(), proprio.size()});
  }
  fp32.BindInput("h0", {h_fp32.data(), h_fp32.size()});
  int8.BindInput("h0", {h_int8.data(), h_int8.size()});
  fp32.BindOutput("actions", {actions_fp32.data(), actions_fp32.size()});
  int8.BindOutput("actions", {actions_int8.data(), actions_int8.size()});
  fp32.BindOutput("hn", {hn_fp32.data(), hn_fp32.size()});
  int8.BindOutput("hn", {hn_int8.data(), hn_int8.size()});
  std::mt19937 rng(50);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  double worst_actions = 0.0, worst_state = 0.0, state_travel = 0.0;
  for (int step = 0; step < 50; ++step) {
    for (float& f : latent) f = uniform(rng);
    for (float& f : proprio) f = uniform(rng);
    ASSERT_EQ(fp32.Run(), RunStatus::kOk);
    ASSERT_EQ(int8.Run(), RunStatus::kOk);
    for (size_t i = 0; i < actions_fp32.size(); ++i)
      worst_actions = std::max(worst_actions, static_cast<double>(std::fabs(actions_int8[i] - actions_fp32[i])));
    for (size_t i = 0; i < hn_fp32.size(); ++i) {
      worst_state = std::max(worst_state, static_cast<double>(std::fabs(hn_int8[i] - hn_fp32[i])));
      state_travel = std::max(state_travel, static_cast<double>(std::fabs(hn_fp32[i] - h_fp32[i])));
    }
    ASSERT_LE(worst_actions, kInt8Tolerance) << "step " << step;
    ASSERT_LE(worst_state, kInt8Tolerance) << "step " << step;
    h_fp32 = hn_fp32;
    h_int8 = hn_int8;
  }
  EXPECT_GT(state_travel, 0.1);
}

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

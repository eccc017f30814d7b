// burrow-infer end to end: the real executable on a model file, JSON in and out.

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/policy/engine/test_models.h"

namespace burrow::policy::engine {
namespace {

const std::string kTool = BURROW_BINARY_DIR "/bin/burrow-infer";
const std::string kDir = BURROW_BINARY_DIR "/burrow_infer_test/";

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result Invoke(const std::string& args) {
  Result r;
  FILE* pipe = popen((kTool + " " + args + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class BurrowInfer : public ::testing::Test {
 protected:
  // ctest runs these tests in parallel processes: each gets files of its own.
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    model_ = kDir + name + ".onnx";
    inputs_ = kDir + name + ".in.json";
    outputs_ = kDir + name + ".out.json";
    ASSERT_EQ(std::system(("mkdir -p " + kDir).c_str()), 0);
    std::ofstream(model_, std::ios::binary) << test_models::TinyGemmReluModel();
  }
  void WriteInputs(const nlohmann::json& j) { std::ofstream(inputs_) << j.dump(); }
  nlohmann::json ReadOutputs() { return nlohmann::json::parse(std::ifstream(outputs_)); }
  std::string RunArgs() {
    return "run --model " + model_ + " --inputs " + inputs_ + " --outputs " + outputs_;
  }

  std::string model_;
  std::string inputs_;
  std::string outputs_;
};

nlohmann::json Tensor(std::vector<int64_t> shape, std::vector<float> data) {
  return {{"shape", shape}, {"data", data}};
}

TEST_F(BurrowInfer, RunWritesOutputsForOneCase) {
  WriteInputs({{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3, 4})}}}});
  const Result r = Invoke(RunArgs());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json out = ReadOutputs();
  EXPECT_EQ(out.at("outputs").at("y").at("shape"), nlohmann::json({1, 3}));
  EXPECT_EQ(out.at("outputs").at("y").at("data"), nlohmann::json({1.5, 4.5, 0.0}));
}

TEST_F(BurrowInfer, RunMirrorsTheCasesForm) {
  WriteInputs({{"cases",
                {{{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3, 4})}}}},
                 {{"inputs", {{"x", Tensor({1, 4}, {0, 0, 0, -2})}}}}}}});
  const Result r = Invoke(RunArgs());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json out = ReadOutputs();
  ASSERT_EQ(out.at("cases").size(), 2u);
  EXPECT_EQ(out.at("cases")[1].at("outputs").at("y").at("data"), nlohmann::json({0.5, 0.0, 2.25}));
}

TEST_F(BurrowInfer, MissingInputIsAnErrorNamingIt) {
  WriteInputs({{"inputs", nlohmann::json::object()}});
  const Result r = Invoke(RunArgs());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("input 'x' is missing"), std::string::npos) << r.output;
}

TEST_F(BurrowInfer, ExtraInputIsAnErrorNamingIt) {
  WriteInputs({{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3, 4})}, {"bogus", Tensor({1}, {0})}}}});
  const Result r = Invoke(RunArgs());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("input 'bogus' is not an input of the model"), std::string::npos) << r.output;
}

TEST_F(BurrowInfer, MisShapedInputIsAnErrorNamingIt) {
  WriteInputs({{"inputs", {{"x", Tensor({4}, {1, 2, 3, 4})}}}});
  const Result r = Invoke(RunArgs());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("input 'x' has shape [4], the model expects [1,4]"), std::string::npos) << r.output;
  WriteInputs({{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3})}}}});
  const Result short_data = Invoke(RunArgs());
  EXPECT_NE(short_data.exit_code, 0);
  EXPECT_NE(short_data.output.find("input 'x' has 3 values for shape [1,4]"), std::string::npos)
      << short_data.output;
}

TEST_F(BurrowInfer, InspectReportsShapesArenaAndFusions) {
  const Result r = Invoke("inspect " + model_ + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("inputs")[0].at("shape"), nlohmann::json({1, 4}));
  EXPECT_EQ(j.at("macs"), 12);
  EXPECT_EQ(j.at("parameters"), 15);
  EXPECT_GT(j.at("arena_bytes").get<int64_t>(), 0);
  EXPECT_EQ(j.at("fusions"), nlohmann::json({"Gemm+Relu at fc"}));
  EXPECT_EQ(j.at("op_histogram").at("Gemm"), 1);
}

TEST_F(BurrowInfer, BenchReportsLatencyAndZeroAllocations) {
  const Result r = Invoke("bench --model " + model_ + " --iterations 200 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("iterations"), 200);
  EXPECT_EQ(j.at("allocations_per_run"), 0.0);
  EXPECT_LE(j.at("median_us").get<double>(), j.at("p90_us").get<double>());
  EXPECT_LE(j.at("p90_us").get<double>(), j.at("p99_us").get<double>());
  EXPECT_LE(j.at("p99_us").get<double>(), j.at("max_us").get<double>());
}

// --weights bf16: inspect reports the storage and fewer bytes; run and bench load that way. The
// tiny model's weights (halves and integers) are exact in bf16, so its outputs do not move.
TEST_F(BurrowInfer, WeightsOptionSelectsBf16Storage) {
  const Result fp32 = Invoke("inspect " + model_ + " --json");
  const Result bf16 = Invoke("inspect " + model_ + " --weights bf16 --json");
  ASSERT_EQ(fp32.exit_code, 0) << fp32.output;
  ASSERT_EQ(bf16.exit_code, 0) << bf16.output;
  const nlohmann::json f = nlohmann::json::parse(fp32.output), b = nlohmann::json::parse(bf16.output);
  EXPECT_EQ(f.at("weights"), "fp32");
  EXPECT_EQ(b.at("weights"), "bf16");
  EXPECT_LT(b.at("weight_bytes").get<int64_t>(), f.at("weight_bytes").get<int64_t>());

  WriteInputs({{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3, 4})}}}});
  const Result run = Invoke(RunArgs() + " --weights bf16");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(ReadOutputs().at("outputs").at("y").at("data"), nlohmann::json({1.5, 4.5, 0.0}));

  const Result bench = Invoke("bench --model " + model_ + " --weights bf16 --iterations 50 --json");
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  EXPECT_EQ(nlohmann::json::parse(bench.output).at("weights"), "bf16");

  const Result wrong = Invoke("inspect " + model_ + " --weights fp16");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.output.find("fp16 not in {fp32,bf16,int8}"), std::string::npos) << wrong.output;
}

// --weights int8: inspect says so (text and JSON) with a quarter of the weight bytes plus the row
// scales; run and bench load that way. The tiny model's outputs move by the quantisation only.
TEST_F(BurrowInfer, WeightsOptionSelectsInt8Storage) {
  const Result fp32 = Invoke("inspect " + model_ + " --json");
  const Result int8 = Invoke("inspect " + model_ + " --weights int8 --json");
  ASSERT_EQ(fp32.exit_code, 0) << fp32.output;
  ASSERT_EQ(int8.exit_code, 0) << int8.output;
  const nlohmann::json f = nlohmann::json::parse(fp32.output), q = nlohmann::json::parse(int8.output);
  EXPECT_EQ(q.at("weights"), "int8");
  EXPECT_LT(q.at("weight_bytes").get<int64_t>(), f.at("weight_bytes").get<int64_t>());
  const Result text = Invoke("inspect " + model_ + " --weights int8");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("weights:    int8, " + std::to_string(q.at("weight_bytes").get<int64_t>()) +
                             " bytes stored"),
            std::string::npos)
      << text.output;

  WriteInputs({{"inputs", {{"x", Tensor({1, 4}, {1, 2, 3, 4})}}}});
  const Result run = Invoke(RunArgs() + " --weights int8");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<double> y = ReadOutputs().at("outputs").at("y").at("data").get<std::vector<double>>();
  ASSERT_EQ(y.size(), 3u);
  const double want[3] = {1.5, 4.5, 0.0};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[i], want[i], 0.05) << "element " << i;

  const Result bench = Invoke("bench --model " + model_ + " --weights int8 --iterations 50 --json");
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  const nlohmann::json b = nlohmann::json::parse(bench.output);
  EXPECT_EQ(b.at("weights"), "int8");
  EXPECT_EQ(b.at("allocations_per_run"), 0.0);
}

TEST_F(BurrowInfer, CorruptModelIsAnErrorNotACrash) {
  std::ofstream(model_, std::ios::binary) << "definitely not protobuf";
  const Result r = Invoke("inspect " + model_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("not a valid ONNX model"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace burrow::policy::engine

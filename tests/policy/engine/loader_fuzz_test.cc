// Loader robustness: truncated and randomly mutated model files must give a LoadError or a model
// that runs, never a crash, hang or other exception. Bounded and seeded, so it is a unit test;
// under ASan/UBSan it also catches out-of-bounds reads a mutated shape could cause.

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "policy/engine/model.h"
#include "policy/engine/session.h"
#include "tests/policy/engine/test_models.h"

namespace burrow::policy::engine {
namespace {

enum class Outcome { kRejected, kRan };

// Loads the bytes; when they load, runs them once on zero inputs.
Outcome LoadAndRun(const std::string& bytes) {
  std::unique_ptr<Model> model;
  try {
    model = std::make_unique<Model>(Model::FromBytes(bytes));
  } catch (const LoadError&) {
    return Outcome::kRejected;
  }
  Session session(*model);
  std::vector<std::vector<float>> buffers;
  for (const TensorInfo& info : model->inputs()) {
    buffers.emplace_back(info.size, 0.5f);
    session.BindInput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  for (const TensorInfo& info : model->outputs()) {
    buffers.emplace_back(info.size, 0.0f);
    session.BindOutput(info.name, {buffers.back().data(), buffers.back().size()});
  }
  EXPECT_EQ(session.Run(), RunStatus::kOk);
  return Outcome::kRan;
}

TEST(LoaderFuzz, EveryTruncationIsRejectedOrRuns) {
  const std::string bytes = test_models::KitchenSinkModel();
  int rejected = 0;
  const size_t step = std::max<size_t>(1, bytes.size() / 300);
  for (size_t length = 0; length < bytes.size(); length += step) {
    if (LoadAndRun(bytes.substr(0, length)) == Outcome::kRejected) ++rejected;
  }
  EXPECT_GT(rejected, 0);
}

TEST(LoaderFuzz, RandomByteMutationsAreRejectedOrRun) {
  std::mt19937 rng(20261213);
  const std::vector<std::string> seeds = {test_models::KitchenSinkModel(), test_models::TinyGemmReluModel()};
  int rejected = 0, ran = 0;
  for (int iteration = 0; iteration < 4000; ++iteration) {
    std::string bytes = seeds[iteration % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % bytes.size();
      switch (rng() % 3) {
        case 0:
          bytes[at] = static_cast<char>(rng());
          break;  // overwrite
        case 1:
          bytes[at] = static_cast<char>(bytes[at] ^ (1 << (rng() % 8)));
          break;  // flip a bit
        default:
          bytes.erase(at, 1 + rng() % 4);
          break;  // delete a few bytes
      }
      if (bytes.empty()) break;
    }
    (LoadAndRun(bytes) == Outcome::kRejected ? rejected : ran)++;
  }
  // Both outcomes occur: mutations hit weights (still loads) and structure (rejected).
  EXPECT_GT(rejected, 0);
  EXPECT_GT(ran, 0);
}

}  // namespace
}  // namespace burrow::policy::engine

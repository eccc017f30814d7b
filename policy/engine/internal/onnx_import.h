#pragma once
// ONNX ModelProto -> Program: static shapes at batch 1, constant folding, fusion, weight packing
// and arena planning. Every failure is a LoadError naming the node and op type.

#include <memory>
#include <string>

#include "policy/engine/internal/program.h"

namespace burrow::policy::engine::internal {

// Parses serialized ModelProto bytes and compiles them; throws LoadError.
std::unique_ptr<Program> ImportOnnx(const std::string& bytes, const LoadOptions& options);

}  // namespace burrow::policy::engine::internal

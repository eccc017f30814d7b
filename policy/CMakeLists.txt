# policy/engine: burrow's built-in inference engine (burrow_engine).
# policy/: policy bundles — policy.yaml + ONNX stages — and the PolicyRuntime (burrow_policy).
# (Two owners edit this file: the engine block and the bundle block are independent.)
add_subdirectory(engine)

add_library(burrow_policy
  bundle.cc
  depth_preprocessor.cc
  depth_stage.cc
  internal/stage_graph.cc
  policy_runtime.cc
)
burrow_target_defaults(burrow_policy)
target_include_directories(burrow_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_policy PUBLIC burrow_common PRIVATE burrow_engine)

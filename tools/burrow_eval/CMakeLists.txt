# burrow-eval: sim-in-the-loop harness and pipe benchmark (docs/eval.md). Needs the simulator
# (tools/CMakeLists.txt adds this folder only when burrow_sim exists).
add_library(burrow_eval STATIC
  child_process.cc
  judge.cc
  report.cc
  suite.cc
  trial.cc
  truth_recorder.cc
)
burrow_target_defaults(burrow_eval)
target_include_directories(burrow_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_eval PUBLIC burrow_sim burrow_controller nlohmann_json::nlohmann_json yaml-cpp
  Threads::Threads)

add_executable(burrow-eval main.cc)
burrow_target_defaults(burrow-eval)
target_link_libraries(burrow-eval PRIVATE burrow_eval CLI11::CLI11)
target_compile_definitions(burrow-eval PRIVATE
  BURROW_PYTHON="${BURROW_PYTHON}"
  BURROW_PLOT_EVAL_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot_eval.py")
install(TARGETS burrow-eval RUNTIME DESTINATION bin)

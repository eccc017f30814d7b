# Engine tests. Unit tests build their models in C++; golden tests compare against PyTorch
# references that make_golden_models.py writes into the build tree at test time.
add_library(burrow_engine_test_models STATIC test_models.cc)
burrow_target_defaults(burrow_engine_test_models)
target_include_directories(burrow_engine_test_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_engine_test_models PUBLIC onnx_proto protobuf::libprotobuf)

burrow_add_test(arena_planner_test SOURCES arena_planner_test.cc LIBS burrow_engine)

# The golden references are a ctest fixture: generated once, before any golden test runs.
set(BURROW_ENGINE_GOLDEN_DIR ${PROJECT_BINARY_DIR}/golden/engine)
add_test(NAME engine_golden_generate
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_golden_models.py ${BURROW_ENGINE_GOLDEN_DIR})
set_tests_properties(engine_golden_generate PROPERTIES
  FIXTURES_SETUP engine_golden LABELS golden TIMEOUT 600)

# burrow_add_test has no fixture option, so the golden executable is declared here directly.
add_executable(engine_golden_test golden_test.cc)
burrow_target_defaults(engine_golden_test)
target_link_libraries(engine_golden_test PRIVATE burrow_engine burrow_allocation_counter nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
target_compile_definitions(engine_golden_test PRIVATE
  BURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BURROW_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(engine_golden_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(engine_golden_test
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  PROPERTIES LABELS golden FIXTURES_REQUIRED engine_golden TIMEOUT 300
  DISCOVERY_TIMEOUT 60)

burrow_add_test(engine_model_test SOURCES model_test.cc LIBS burrow_engine burrow_engine_test_models)
burrow_add_test(engine_session_test SOURCES session_test.cc
  LIBS burrow_engine burrow_engine_test_models burrow_allocation_counter)
burrow_add_test(engine_vector_kernels_test SOURCES vector_kernels_test.cc LIBS burrow_engine)
burrow_add_test(engine_loader_fuzz_test SOURCES loader_fuzz_test.cc LIBS burrow_engine burrow_engine_test_models)

# The burrow-infer executable end to end (child processes, hence `integration`).
if(TARGET burrow-infer)
  burrow_add_test(burrow_infer_test SOURCES burrow_infer_test.cc
    LIBS burrow_engine_test_models nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(burrow_infer_test burrow-infer)
endif()

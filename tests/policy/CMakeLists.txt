burrow_add_test(bundle_test SOURCES bundle_test.cc LIBS burrow_policy)

# Probe graphs and the Python re-implementation of the robot_lab recipe, made at test time.
add_test(NAME policy_runtime_fixtures
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_runtime_fixtures.py
          ${PROJECT_BINARY_DIR}/tests/policy_fixtures)
set_tests_properties(policy_runtime_fixtures PROPERTIES FIXTURES_SETUP policy_runtime_fixtures LABELS unit)
burrow_add_test(policy_runtime_test SOURCES policy_runtime_test.cc
  LIBS burrow_policy burrow_allocation_counter nlohmann_json::nlohmann_json FIXTURES policy_runtime_fixtures)
burrow_add_test(depth_stage_test SOURCES depth_stage_test.cc
  LIBS burrow_policy burrow_allocation_counter FIXTURES policy_runtime_fixtures)
add_dependencies(depth_stage_test pipe_student_reference)

# Depth preprocessing (docs/depth.md): unit tests, then golden comparisons with tools/depth_reference.py.
burrow_add_test(depth_preprocessor_test SOURCES depth_preprocessor_test.cc LIBS burrow_policy burrow_allocation_counter)
# Golden references (tools/depth_reference.py) and frames, made at test time; with the simulator
# they include burrow-sim's D435 in the pipe scenario, rendered by render_pipe_depth.
set(BURROW_DEPTH_GOLDEN_DIR ${PROJECT_BINARY_DIR}/golden/depth)
set(depth_fixture_args)
if(TARGET burrow_sim)
  add_executable(render_pipe_depth render_pipe_depth.cc)
  burrow_target_defaults(render_pipe_depth)
  target_link_libraries(render_pipe_depth PRIVATE burrow_sim ${OpenCV_LIBS})
  target_include_directories(render_pipe_depth SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(render_pipe_depth PRIVATE BURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(render_pipe_depth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  set(depth_fixture_args --pipe-renderer $<TARGET_FILE:render_pipe_depth>)
endif()
add_test(NAME depth_golden_generate
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_depth_fixtures.py ${BURROW_DEPTH_GOLDEN_DIR}
          ${depth_fixture_args})
set_tests_properties(depth_golden_generate PROPERTIES FIXTURES_SETUP depth_golden LABELS golden TIMEOUT 300)
burrow_add_test(depth_golden_test SOURCES depth_golden_test.cc LIBS burrow_policy nlohmann_json::nlohmann_json
  LABELS golden FIXTURES depth_golden)
if(TARGET render_pipe_depth)
  target_compile_definitions(depth_golden_test PRIVATE BURROW_DEPTH_PIPE_FRAMES)
  add_dependencies(depth_golden_test render_pipe_depth)
endif()
# The reference itself against OpenCV's and torch's resize, and its command line.
add_test(NAME depth_reference_test
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/depth_reference_test.py -v)
set_tests_properties(depth_reference_test PROPERTIES LABELS golden TIMEOUT 300)

burrow_add_test(bundle_test SOURCES bundle_test.cc LIBS burrow_policy)

# Probe graphs and the Python re-implementation of the robot_lab recipe, made at test time.
add_test(NAME policy_runtime_fixtures
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_runtime_fixtures.py
          ${PROJECT_BINARY_DIR}/tests/policy_fixtures)
set_tests_properties(policy_runtime_fixtures PROPERTIES FIXTURES_SETUP policy_runtime_fixtures LABELS unit)
burrow_add_test(policy_runtime_test SOURCES policy_runtime_test.cc
  LIBS burrow_policy burrow_allocation_counter nlohmann_json::nlohmann_json FIXTURES policy_runtime_fixtures)

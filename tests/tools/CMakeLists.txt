# tools/export_policy.py through burrow-infer (torch at test time).
add_test(NAME export_policy_tool
  COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_export_policy.py
          $<TARGET_FILE:burrow-infer> ${PROJECT_BINARY_DIR}/tests/export_policy)
set_tests_properties(export_policy_tool PROPERTIES LABELS golden TIMEOUT 300)
# tools/train: needs the batch environment's Python module (only built with the simulator).
if(TARGET burrow_sim_py AND TARGET burrow-infer AND NOT BURROW_SANITIZE)
  add_subdirectory(train)
endif()
# burrow-eval (only built with the simulator).
if(TARGET burrow_eval)
  add_subdirectory(burrow_eval)
endif()

burrow_add_test(allocation_counter_test SOURCES allocation_counter_test.cc LIBS burrow_allocation_counter)

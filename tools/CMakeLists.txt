# tools: burrow-infer, burrow-eval, the allocation counter they and the tests share, and the
# Python scripts (export_policy.py, plot_log.py, plot_eval.py).
add_subdirectory(allocation_counter)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/burrow_infer/CMakeLists.txt)
  add_subdirectory(burrow_infer)
endif()
# burrow-eval drives burrow-sim: only with the simulator.
if(TARGET burrow_sim)
  add_subdirectory(burrow_eval)
endif()

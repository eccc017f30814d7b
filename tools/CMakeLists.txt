# tools: burrow-infer, burrow-eval, burrow-camera, the allocation counter they and the tests
# share, and the Python scripts (export_policy.py, plot_log.py, plot_eval.py).
add_subdirectory(allocation_counter)
add_subdirectory(burrow_camera)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/burrow_infer/CMakeLists.txt)
  add_subdirectory(burrow_infer)
endif()
# burrow-eval drives burrow-sim: only with the simulator.
if(TARGET burrow_sim)
  add_subdirectory(burrow_eval)
endif()

# The untrained reference depth student (tools/pipe_student.py, PyTorch): generated at build time
# into build/policies/ for the depth tests and the depth benchmark; not needed on the robot.
if(BURROW_BUILD_TESTS)
  set(BURROW_PIPE_STUDENT_REFERENCE ${PROJECT_BINARY_DIR}/policies/go2_pipe_student_reference)
  add_custom_command(
    OUTPUT ${BURROW_PIPE_STUDENT_REFERENCE}/policy.yaml
    COMMAND ${BURROW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pipe_student.py reference ${BURROW_PIPE_STUDENT_REFERENCE}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipe_student.py
    COMMENT "Exporting the reference depth student to ${BURROW_PIPE_STUDENT_REFERENCE}")
  add_custom_target(pipe_student_reference ALL DEPENDS ${BURROW_PIPE_STUDENT_REFERENCE}/policy.yaml)
endif()

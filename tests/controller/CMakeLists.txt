burrow_add_test(deploy_config_test SOURCES deploy_config_test.cc LIBS burrow_controller)
burrow_add_test(preflight_check_test SOURCES preflight_check_test.cc LIBS burrow_controller)
add_dependencies(preflight_check_test pipe_student_reference)  # a bundle with a depth stage
burrow_add_test(journal_stream_test SOURCES journal_stream_test.cc LIBS burrow_controller)
burrow_add_test(state_machine_test SOURCES state_machine_test.cc LIBS burrow_controller)
burrow_add_test(control_cycle_test SOURCES control_cycle_test.cc
  LIBS burrow_controller burrow_allocation_counter FIXTURES policy_runtime_fixtures)
burrow_add_test(depth_worker_test SOURCES depth_worker_test.cc
  LIBS burrow_controller FIXTURES policy_runtime_fixtures)
burrow_add_test(run_log_test SOURCES run_log_test.cc LIBS burrow_controller nlohmann_json::nlohmann_json)
burrow_add_test(control_socket_test SOURCES control_socket_test.cc LIBS burrow_controller nlohmann_json::nlohmann_json)
if(TARGET burrow_sim)
  # The batch environment's stand-up against ControlCycle's Passive, StandUp and Stand.
  burrow_add_test(stand_up_parity_test SOURCES stand_up_parity_test.cc LIBS burrow_controller burrow_sim
    FIXTURES policy_runtime_fixtures)
endif()
if(TARGET burrow_eval)
  burrow_add_test(sim_in_the_loop_test SOURCES sim_in_the_loop_test.cc
    LIBS burrow_controller burrow_eval burrow_allocation_counter nlohmann_json::nlohmann_json
    LABELS integration TIMEOUT 240 FIXTURES policy_runtime_fixtures)
  add_dependencies(sim_in_the_loop_test burrow-sim burrow-controller dds_loopback_peer pipe_student_reference
    burrow-controller-test-hooks)
  # burrow-controller once more with its test hook (SIGUSR1 stalls the control thread, see
  # controller/main.cc), for the watchdog test only; it lands in tests/ and is never installed.
  add_executable(burrow-controller-test-hooks ${PROJECT_SOURCE_DIR}/controller/main.cc)
  burrow_target_defaults(burrow-controller-test-hooks)
  target_compile_definitions(burrow-controller-test-hooks PRIVATE BURROW_TEST_HOOKS)
  target_link_libraries(burrow-controller-test-hooks PRIVATE burrow_controller CLI11::CLI11 PkgConfig::SYSTEMD)
  set_target_properties(burrow-controller-test-hooks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
endif()

# `cmake --install` into a temporary prefix, then the installed programs, config and unit.
burrow_add_test(install_test SOURCES install_test.cc LIBS burrow_common LABELS integration TIMEOUT 300)
if(BURROW_BUILD_SIM)
  set(burrow_install_has_sim 1)
else()
  set(burrow_install_has_sim 0)
endif()
target_compile_definitions(install_test PRIVATE BURROW_CMAKE_COMMAND="${CMAKE_COMMAND}"
  BURROW_INSTALL_HAS_SIM=${burrow_install_has_sim})
foreach(program burrow-controller burrow-ctl burrow-dds burrow-infer burrow-camera burrow-sim burrow-eval)
  if(TARGET ${program})
    add_dependencies(install_test ${program})
  endif()
endforeach()

# The service unit, with build-tree paths so verify can check that its programs exist; and a
# deliberately broken copy, to show the check can fail.
set(BURROW_BIN_DIR ${PROJECT_BINARY_DIR}/bin)
set(BURROW_CONFIG_DIR ${PROJECT_SOURCE_DIR}/config)
set(BURROW_DOC_DIR ${PROJECT_SOURCE_DIR}/docs)
configure_file(${PROJECT_SOURCE_DIR}/config/systemd/burrow.service.in
  ${PROJECT_BINARY_DIR}/tests/systemd/burrow.service @ONLY)
file(READ ${PROJECT_BINARY_DIR}/tests/systemd/burrow.service burrow_unit_text)
string(REPLACE "WatchdogSec=2" "WatchdogSec=two" burrow_unit_text "${burrow_unit_text}")
file(WRITE ${PROJECT_BINARY_DIR}/tests/systemd/broken/burrow.service "${burrow_unit_text}")
add_test(NAME systemd_unit_verifies
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_systemd_unit.sh ${PROJECT_BINARY_DIR}/tests/systemd/burrow.service)
add_test(NAME systemd_unit_check_catches_errors
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_systemd_unit.sh --expect-failure
          ${PROJECT_BINARY_DIR}/tests/systemd/broken/burrow.service)
set_tests_properties(systemd_unit_verifies systemd_unit_check_catches_errors PROPERTIES LABELS unit)
# The unit's ExecStart must exist for systemd-analyze verify.
add_dependencies(burrow_unit_tests burrow-controller)

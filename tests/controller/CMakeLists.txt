burrow_add_test(deploy_config_test SOURCES deploy_config_test.cc LIBS burrow_controller)
burrow_add_test(preflight_check_test SOURCES preflight_check_test.cc LIBS burrow_controller)
burrow_add_test(state_machine_test SOURCES state_machine_test.cc LIBS burrow_controller)
burrow_add_test(control_cycle_test SOURCES control_cycle_test.cc
  LIBS burrow_controller burrow_allocation_counter FIXTURES policy_runtime_fixtures)
burrow_add_test(run_log_test SOURCES run_log_test.cc LIBS burrow_controller nlohmann_json::nlohmann_json)
burrow_add_test(control_socket_test SOURCES control_socket_test.cc LIBS burrow_controller)
if(TARGET burrow_eval)
  burrow_add_test(sim_in_the_loop_test SOURCES sim_in_the_loop_test.cc
    LIBS burrow_controller burrow_eval burrow_allocation_counter nlohmann_json::nlohmann_json
    LABELS integration TIMEOUT 240 FIXTURES policy_runtime_fixtures)
  add_dependencies(sim_in_the_loop_test burrow-sim burrow-controller dds_loopback_peer)
endif()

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

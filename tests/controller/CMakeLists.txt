burrow_add_test(deploy_config_test SOURCES deploy_config_test.cc LIBS burrow_controller)
burrow_add_test(preflight_check_test SOURCES preflight_check_test.cc LIBS burrow_controller)
burrow_add_test(state_machine_test SOURCES state_machine_test.cc LIBS burrow_controller)
burrow_add_test(control_cycle_test SOURCES control_cycle_test.cc
  LIBS burrow_controller burrow_allocation_counter FIXTURES policy_runtime_fixtures)
burrow_add_test(run_log_test SOURCES run_log_test.cc LIBS burrow_controller nlohmann_json::nlohmann_json)
burrow_add_test(control_socket_test SOURCES control_socket_test.cc LIBS burrow_controller)
if(TARGET burrow-sim)
  burrow_add_test(sim_in_the_loop_test SOURCES sim_in_the_loop_test.cc
    LIBS burrow_controller burrow_sim burrow_allocation_counter nlohmann_json::nlohmann_json
    LABELS integration TIMEOUT 240 FIXTURES policy_runtime_fixtures)
  add_dependencies(sim_in_the_loop_test burrow-sim burrow-controller dds_loopback_peer)
endif()

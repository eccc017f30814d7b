# burrow_controller: the real-time control loop, state machine, safety supervisor, logging, the
# deploy config and pre-flight checks; plus the burrow-controller and burrow-ctl executables.
add_library(burrow_controller
  control_cycle.cc
  control_loop.cc
  control_socket.cc
  dds_robot.cc
  deploy_config.cc
  depth_worker.cc
  operator_input.cc
  preflight_check.cc
  privileged_feed.cc
  realtime.cc
  run_log.cc
  state_machine.cc
)
burrow_target_defaults(burrow_controller)
target_include_directories(burrow_controller PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_controller PUBLIC burrow_common burrow_policy burrow_drivers_dds burrow_drivers_input
  burrow_drivers_camera)

add_executable(burrow-controller main.cc)
burrow_target_defaults(burrow-controller)
target_link_libraries(burrow-controller PRIVATE burrow_controller CLI11::CLI11 PkgConfig::SYSTEMD)

add_executable(burrow-ctl ctl_main.cc)
burrow_target_defaults(burrow-ctl)
target_link_libraries(burrow-ctl PRIVATE burrow_controller CLI11::CLI11)
install(TARGETS burrow-controller burrow-ctl RUNTIME DESTINATION bin)

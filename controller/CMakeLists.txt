# burrow_controller: the real-time control loop, state machine, safety supervisor, logging, the
# deploy config and pre-flight checks; plus the burrow-controller executable.
add_library(burrow_controller
  deploy_config.cc
  preflight_check.cc
)
burrow_target_defaults(burrow_controller)
target_include_directories(burrow_controller PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_controller PUBLIC burrow_common)

add_executable(burrow-controller main.cc)
burrow_target_defaults(burrow-controller)
target_link_libraries(burrow-controller PRIVATE burrow_controller CLI11::CLI11)
install(TARGETS burrow-controller RUNTIME DESTINATION bin)

# burrow_drivers_input: joystick input for the control loop — the Go2 remote (DDS), evdev
# gamepads and a terminal keyboard as GamepadSources, command shaping and button-combo events.
add_library(burrow_drivers_input
  command_shaper.cc
  evdev_gamepad_source.cc
  go2_remote.cc
  internal/evdev_decoder.cc
  joystick_events.cc
  keyboard_source.cc
)
burrow_target_defaults(burrow_drivers_input)
target_include_directories(burrow_drivers_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_drivers_input PUBLIC burrow_common burrow_drivers_dds Threads::Threads)

# Unit tests: no processes, no network (also run under ASan/UBSan). The evdev and keyboard tests
# start the sources' reader threads on pipes and ptys.
burrow_add_test(go2_remote_test SOURCES go2_remote_test.cc LIBS burrow_drivers_input)
burrow_add_test(joystick_events_test SOURCES joystick_events_test.cc LIBS burrow_drivers_input)
burrow_add_test(command_shaper_test SOURCES command_shaper_test.cc LIBS burrow_drivers_input burrow_allocation_counter)
burrow_add_test(joystick_test SOURCES joystick_test.cc LIBS burrow_drivers_input burrow_allocation_counter)
burrow_add_test(evdev_decoder_test SOURCES evdev_decoder_test.cc LIBS burrow_drivers_input)
burrow_add_test(evdev_gamepad_source_test SOURCES evdev_gamepad_source_test.cc
  LIBS burrow_drivers_input burrow_allocation_counter TIMEOUT 60)
# openpty is in libutil before glibc 2.34 (the robot's Ubuntu 20.04).
burrow_add_test(keyboard_source_test SOURCES keyboard_source_test.cc LIBS burrow_drivers_input util TIMEOUT 60)

# Integration: real Cyclone DDS on loopback.
burrow_add_test(go2_remote_source_test SOURCES go2_remote_source_test.cc
  LIBS burrow_drivers_input burrow_allocation_counter LABELS integration TIMEOUT 60)

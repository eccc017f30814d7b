# burrow-camera: list V4L2 nodes, record a depth stream, summarise a recording (docs/camera.md).
add_executable(burrow-camera main.cc)
burrow_target_defaults(burrow-camera)
target_link_libraries(burrow-camera PRIVATE burrow_drivers_camera CLI11::CLI11)
install(TARGETS burrow-camera RUNTIME DESTINATION bin)

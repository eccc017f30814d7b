# burrow_drivers_camera: depth frames for the policy's depth stage (docs/camera.md) — the D435 over
# V4L2, burrow-sim's DDS depth topic, and recordings (write and replay). The DepthImage IDL is
# compiled by idlc into the build tree at build time, here rather than in sim_bridge so the
# controller reads it without the simulator.

include(BurrowIdl)
set(BURROW_CAMERA_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
set(BURROW_CAMERA_GENERATED_SOURCES)
burrow_idl_c_sources(BURROW_CAMERA_GENERATED_SOURCES ${BURROW_CAMERA_GENERATED_DIR}/drivers/camera/idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/depth_image.idl)

add_library(burrow_drivers_camera
  ${BURROW_CAMERA_GENERATED_SOURCES}
  dds_depth_source.cc
  depth_frame.cc
  depth_recording.cc
  depth_source.cc
  v4l2_depth_source.cc
  v4l2_discovery.cc
)
burrow_target_defaults(burrow_drivers_camera)
target_include_directories(burrow_drivers_camera PUBLIC ${PROJECT_SOURCE_DIR} ${BURROW_CAMERA_GENERATED_DIR})
target_link_libraries(burrow_drivers_camera PUBLIC burrow_common burrow_drivers_dds Threads::Threads
  PRIVATE ${OpenCV_LIBS})
target_include_directories(burrow_drivers_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

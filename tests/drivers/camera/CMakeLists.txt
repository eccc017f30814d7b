# Camera sources. Unit: sequence tracking, frame/sample validation, V4L2 node selection and its
# error text (synthetic candidates, fake nodes in a temporary directory), recording and replay
# (real files, the recorder's writer thread). Integration: the DDS source over real Cyclone DDS on
# loopback, against a test writer and against the real burrow-sim; the burrow-camera tool.
burrow_add_test(camera_depth_source_test SOURCES depth_source_test.cc LIBS burrow_drivers_camera)
burrow_add_test(camera_v4l2_discovery_test SOURCES v4l2_discovery_test.cc LIBS burrow_drivers_camera)
burrow_add_test(camera_v4l2_depth_source_test SOURCES v4l2_depth_source_test.cc LIBS burrow_drivers_camera)
burrow_add_test(camera_depth_recording_test SOURCES depth_recording_test.cc LIBS burrow_drivers_camera
  burrow_allocation_counter ${OpenCV_LIBS})
target_include_directories(camera_depth_recording_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
burrow_add_test(camera_dds_depth_source_test SOURCES dds_depth_source_test.cc LIBS burrow_drivers_camera
  burrow_allocation_counter LABELS integration TIMEOUT 60)
if(BURROW_BUILD_SIM)
  # burrow-sim as a process; the in-process SimRobot gives the expected camera model and first frame.
  burrow_add_test(camera_dds_depth_source_sim_test SOURCES dds_depth_source_sim_test.cc
    LIBS burrow_drivers_camera burrow_sim LABELS integration TIMEOUT 120)
  add_dependencies(camera_dds_depth_source_sim_test burrow-sim)
endif()
# burrow-camera as a process (its DDS recording needs burrow-sim and is skipped without it).
burrow_add_test(camera_burrow_camera_tool_test SOURCES burrow_camera_tool_test.cc LIBS burrow_drivers_camera
  ${OpenCV_LIBS} LABELS integration TIMEOUT 120)
target_include_directories(camera_burrow_camera_tool_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(camera_burrow_camera_tool_test burrow-camera)
if(TARGET burrow-sim)
  add_dependencies(camera_burrow_camera_tool_test burrow-sim)
endif()

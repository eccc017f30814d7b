# burrow_common: what every layer shares — strict YAML config reading, the robot description
# (RobotModel: joint names, limits, the three joint orders, poses), posture moves, the robot state value types
# and real-time primitives (SeqLock, thread priority and pinning).
add_library(burrow_common
  domain_lease.cc
  numbered_nodes.cc
  posture.cc
  robot_model.cc
  thread_priority.cc
  yaml_reader.cc
)
burrow_target_defaults(burrow_common)
target_include_directories(burrow_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_common
  PUBLIC yaml-cpp Eigen3::Eigen Threads::Threads
  PRIVATE PkgConfig::URDFDOM)

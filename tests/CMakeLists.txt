# ctest suite. Labels: `unit` (fast, no processes or network; also run under ASan/UBSan in CI),
# `integration` (real processes, real DDS on loopback, real MuJoCo), `golden` (against PyTorch).
include(GoogleTest)

# burrow_add_test(<name> SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
function(burrow_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  burrow_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    BURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BURROW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir common drivers/dds drivers/camera drivers/input policy policy/engine controller sim_bridge tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

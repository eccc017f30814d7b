cmake_minimum_required(VERSION 3.16)
project(burrow VERSION 0.1.0 LANGUAGES C CXX)

# burrow: onboard real-time deployment controller for a Unitree Go2 in narrow pipes.
# Each top-level folder is one library target (burrow_<folder> or burrow_drivers_<sub>);
# executables land in ${CMAKE_BINARY_DIR}/bin.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(BURROW_BUILD_SIM "Build the MuJoCo fake Go2 (burrow-sim); not needed on the robot" ON)
option(BURROW_BUILD_TESTS "Build the test suite" ON)
option(BURROW_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(BURROW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BURROW_WERROR "Treat warnings as errors" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(BurrowOptions)
include(BurrowDependencies)

# The source tree's config/ is the default place for robot descriptions, deploy files and policies.
set(BURROW_SOURCE_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/config)

add_subdirectory(common)
add_subdirectory(drivers)
add_subdirectory(policy)
add_subdirectory(controller)
if(BURROW_BUILD_SIM)
  add_subdirectory(sim_bridge)
endif()
add_subdirectory(tools)

if(BURROW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BURROW_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Install (docs/deploy-go2.md): executables to bin/ (each folder installs its own), the whole
# config tree to share/burrow/config, so deploy files find the robot description and policies by
# the same relative paths as in the source tree, docs to share/doc/burrow, and the unit to
# lib/systemd/system.
include(GNUInstallDirs)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/burrow/config PATTERN "*.in" EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The systemd unit is filled in at install time, so it points at the prefix actually installed
# to (`cmake --install build --prefix P` gives P/bin/burrow-controller, not the configured prefix).
foreach(_burrow_dir BINDIR DATADIR DOCDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${_burrow_dir}}")
    set(_burrow_install_${_burrow_dir} "${CMAKE_INSTALL_${_burrow_dir}}")
  else()
    set(_burrow_install_${_burrow_dir} "\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_${_burrow_dir}}")
  endif()
endforeach()
# Each prefix gets its own staged copy: two installs at once (the install test's cases run in
# parallel) would otherwise write the same file under each other.
install(CODE "
  set(BURROW_BIN_DIR \"${_burrow_install_BINDIR}\")
  set(BURROW_CONFIG_DIR \"${_burrow_install_DATADIR}/burrow/config\")
  set(BURROW_DOC_DIR \"${_burrow_install_DOCDIR}\")
  string(MD5 _burrow_prefix_id \"\${CMAKE_INSTALL_PREFIX}\")
  set(_burrow_unit \"${CMAKE_BINARY_DIR}/systemd/\${_burrow_prefix_id}/burrow.service\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/config/systemd/burrow.service.in\" \"\${_burrow_unit}\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE FILES \"\${_burrow_unit}\")
  file(REMOVE_RECURSE \"${CMAKE_BINARY_DIR}/systemd/\${_burrow_prefix_id}\")
")

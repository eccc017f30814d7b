# burrow_drivers_dds: the Go2 DDS wire layer (Cyclone DDS C API). The message types are generated
# by idlc from idl/ into the build tree at build time; they are never committed.

set(BURROW_DDS_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
set(BURROW_DDS_IDL_OUT ${BURROW_DDS_GENERATED_DIR}/drivers/dds/idl)
set(BURROW_DDS_GENERATED_SOURCES)
include(BurrowIdl)
burrow_idl_c_sources(BURROW_DDS_GENERATED_SOURCES ${BURROW_DDS_IDL_OUT}
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/unitree_go.idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/unitree_api.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/privileged_state.idl)

add_library(burrow_drivers_dds
  ${BURROW_DDS_GENERATED_SOURCES}
  counting_reader.cc
  crc.cc
  low_cmd.cc
  motion_switcher.cc
  participant.cc
  state_conversion.cc
  validation.cc
)
burrow_target_defaults(burrow_drivers_dds)
target_include_directories(burrow_drivers_dds PUBLIC ${PROJECT_SOURCE_DIR} ${BURROW_DDS_GENERATED_DIR})
target_link_libraries(burrow_drivers_dds PUBLIC burrow_common CycloneDDS::ddsc Threads::Threads)

add_executable(burrow-dds tools/burrow_dds_main.cc)
burrow_target_defaults(burrow-dds)
target_link_libraries(burrow-dds PRIVATE burrow_drivers_dds CLI11::CLI11)
install(TARGETS burrow-dds RUNTIME DESTINATION bin)

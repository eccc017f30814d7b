# tools: see docs/architecture.md
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/burrow_infer/CMakeLists.txt)
  add_subdirectory(burrow_infer)
endif()

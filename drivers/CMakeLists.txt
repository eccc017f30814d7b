# Everything that touches the outside world; one library per subfolder.
foreach(sub dds camera input)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

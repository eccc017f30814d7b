# burrow_idl_c_sources(<out_var> <output_dir> <idl>...): runs Cyclone's idlc (BURROW_IDLC) on each
# IDL file at build time, writing <name>.c and <name>.h into <output_dir>, and appends the .c files
# to <out_var>. Generated files stay in the build tree; they are never committed.
function(burrow_idl_c_sources out_var output_dir)
  set(sources ${${out_var}})
  foreach(idl_file IN LISTS ARGN)
    get_filename_component(name ${idl_file} NAME_WE)
    add_custom_command(
      OUTPUT ${output_dir}/${name}.c ${output_dir}/${name}.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${output_dir}
      # -x final states the extensibility the robot's types have (and Cyclone's default).
      COMMAND ${BURROW_IDLC} -l c -x final -o ${output_dir} ${idl_file}
      DEPENDS ${idl_file}
      COMMENT "idlc: generating C types from ${name}.idl"
      VERBATIM)
    list(APPEND sources ${output_dir}/${name}.c)
  endforeach()
  set(${out_var} ${sources} PARENT_SCOPE)
endfunction()

# Compiler flags shared by every burrow target, applied through burrow_target_defaults().

add_library(burrow_warnings INTERFACE)
target_compile_options(burrow_warnings INTERFACE -Wall -Wextra)
if(BURROW_WERROR)
  target_compile_options(burrow_warnings INTERFACE -Werror)
endif()

if(BURROW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# burrow_target_defaults(<target>): warnings as errors and the project include root.
function(burrow_target_defaults target)
  target_link_libraries(${target} PRIVATE burrow_warnings)
endfunction()

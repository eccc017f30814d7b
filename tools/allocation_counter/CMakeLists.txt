# burrow_allocation_counter: makes heap allocations countable (tests, burrow-infer bench). Linking
# it interposes the process's malloc: link it into executables only, never into a library.
add_library(burrow_allocation_counter STATIC allocation_counter.cc)
burrow_target_defaults(burrow_allocation_counter)
target_include_directories(burrow_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})

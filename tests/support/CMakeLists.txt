# burrow_test_support: helpers shared by tests (AllocationCounter). Linking it replaces the
# global allocation functions of the test binary, so link it only into test executables.
add_library(burrow_test_support STATIC allocation_counter.cc)
burrow_target_defaults(burrow_test_support)
target_include_directories(burrow_test_support PUBLIC ${PROJECT_SOURCE_DIR})

burrow_add_test(allocation_counter_test SOURCES allocation_counter_test.cc LIBS burrow_test_support)

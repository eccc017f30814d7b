# burrow-infer: inspect / run / bench ONNX models on the built-in engine.

# Heap allocation counter shared by `burrow-infer bench` and the engine's tests.
add_library(burrow_allocation_counter STATIC allocation_counter.cc)
burrow_target_defaults(burrow_allocation_counter)
target_include_directories(burrow_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(burrow-infer main.cc)
burrow_target_defaults(burrow-infer)
target_link_libraries(burrow-infer PRIVATE burrow_engine burrow_allocation_counter CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS burrow-infer RUNTIME DESTINATION bin)

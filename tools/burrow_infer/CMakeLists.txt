# burrow-infer: inspect / run / bench ONNX models on the built-in engine.

add_executable(burrow-infer main.cc)
burrow_target_defaults(burrow-infer)
target_link_libraries(burrow-infer PRIVATE burrow_engine burrow_allocation_counter CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS burrow-infer RUNTIME DESTINATION bin)

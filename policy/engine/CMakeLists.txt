# burrow_engine: the built-in ONNX inference engine (loader, static planner, kernels on Eigen).
add_library(burrow_engine
  model.cc
  session.cc
  internal/arena_planner.cc
  internal/constant_pool.cc
  internal/kernels.cc
  internal/onnx_import.cc
  internal/vector_kernels.cc
)
burrow_target_defaults(burrow_engine)
target_include_directories(burrow_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burrow_engine PUBLIC Eigen3::Eigen PRIVATE onnx_proto protobuf::libprotobuf)

# Eigen vectorises only for the instruction set it is compiled for. On x86-64 build the kernels
# for AVX2 + FMA (any x86 CPU since 2013; AVX-512 is left out: GCC 12 warns inside its intrinsics
# headers); aarch64 has NEON in its baseline. Set BURROW_ENGINE_ARCH_FLAGS="" for a generic build.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(burrow_engine_default_arch "-mavx2;-mfma")
else()
  set(burrow_engine_default_arch "")
endif()
set(BURROW_ENGINE_ARCH_FLAGS "${burrow_engine_default_arch}" CACHE STRING
  "Compiler flags (a ;-list) selecting the instruction set of the engine kernels")
# -ffp-contract=fast lets a*b+c become one FMA (ISO C++ mode turns contraction off otherwise):
# faster and no less accurate, and still bit-identical run to run.
set(burrow_engine_kernel_flags ${BURROW_ENGINE_ARCH_FLAGS} -ffp-contract=fast)
set_source_files_properties(internal/kernels.cc internal/vector_kernels.cc PROPERTIES
  COMPILE_OPTIONS "${burrow_engine_kernel_flags}")

# On x86-64 the vector kernels are compiled once more for AVX-512 (namespace avx512), and the int8
# products for AVX-512 VNNI; kernels.cc calls each only on CPUs that have it, so nothing here
# requires either.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_library(burrow_engine_avx512 OBJECT internal/vector_kernels.cc)
  burrow_target_defaults(burrow_engine_avx512)
  target_include_directories(burrow_engine_avx512 PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(burrow_engine_avx512 PRIVATE BURROW_VECTOR_AVX512)
  target_compile_options(burrow_engine_avx512 PRIVATE -mavx512f -mfma -ffp-contract=fast)
  target_sources(burrow_engine PRIVATE $<TARGET_OBJECTS:burrow_engine_avx512>)
  # The int8 products with AVX-512 VNNI (vpdpbusd), run only on CPUs that have it.
  add_library(burrow_engine_avx512vnni OBJECT internal/vector_kernels_vnni.cc)
  burrow_target_defaults(burrow_engine_avx512vnni)
  target_include_directories(burrow_engine_avx512vnni PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(burrow_engine_avx512vnni PRIVATE -mavx512f -mavx512vnni)
  target_sources(burrow_engine PRIVATE $<TARGET_OBJECTS:burrow_engine_avx512vnni>)
endif()

# libFuzzer targets (LANDMESH_FUZZ=ON, clang only; see fuzz/README.md).
#
# The kernels the fuzzer drives are compiled once more here, instrumented
# for coverage (fuzzer-no-link) and with ASan + UBSan, so the rest of the
# library (GDAL, TBB, zstd, writers) is not needed by the fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LANDMESH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(LANDMESH_FUZZ_SANITIZERS address,undefined)
file(GLOB LANDMESH_FUZZ_KERNEL_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/core/*.cpp
  ${PROJECT_SOURCE_DIR}/src/grid/*.cpp
  ${PROJECT_SOURCE_DIR}/src/simplify/*.cpp
  ${PROJECT_SOURCE_DIR}/src/cut/*.cpp
  ${PROJECT_SOURCE_DIR}/src/stitch/*.cpp
  ${PROJECT_SOURCE_DIR}/src/lod/*.cpp)
list(APPEND LANDMESH_FUZZ_KERNEL_SOURCES ${PROJECT_SOURCE_DIR}/src/tiling/tile_plan.cpp)

add_library(landmesh_fuzz_kernels STATIC ${LANDMESH_FUZZ_KERNEL_SOURCES})
target_include_directories(landmesh_fuzz_kernels PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(landmesh_fuzz_kernels PUBLIC
  -g -O2 -fno-omit-frame-pointer
  -fsanitize=${LANDMESH_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined)
# Coverage counters only: comparison tracing (trace-cmp) doubled the time per
# input, and the decoder reads every byte modulo a small range anyway.
target_compile_options(landmesh_fuzz_kernels PRIVATE -fsanitize=fuzzer-no-link -fno-sanitize-coverage=trace-cmp)

add_executable(tile_fuzzer tile_fuzzer.cpp)
target_link_libraries(tile_fuzzer PRIVATE landmesh_fuzz_kernels)
target_compile_options(tile_fuzzer PRIVATE -fsanitize=fuzzer -fno-sanitize-coverage=trace-cmp)
target_link_options(tile_fuzzer PRIVATE -fsanitize=fuzzer,${LANDMESH_FUZZ_SANITIZERS})

cmake_minimum_required(VERSION 3.22)
project(landmesh VERSION 0.7.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No fused multiply-add contraction, whatever -march a user builds with: the
# simplifier's vector row kernels and their scalar twins must round alike
# (include/landmesh/core/triangle_raster.hpp), and the tiles stay the
# same bytes on every x86-64 machine.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-ffp-contract=off)
endif()

option(LANDMESH_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(LANDMESH_BUILD_BENCH "Build the benchmarks (needs libmeshoptimizer-dev)" ${PROJECT_IS_TOP_LEVEL})
set(LANDMESH_SANITIZE "" CACHE STRING "Sanitizers: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
option(LANDMESH_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LandmeshDependencies)
include(LandmeshSanitizers)

# The library: every step of the method, one folder each (see README).
file(GLOB_RECURSE LANDMESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(landmesh_lib STATIC ${LANDMESH_SOURCES})
target_include_directories(landmesh_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(landmesh_lib PUBLIC LANDMESH_VERSION="${PROJECT_VERSION}")
target_compile_options(landmesh_lib PRIVATE -Wall -Wextra)
target_link_libraries(landmesh_lib PUBLIC GDAL::GDAL TBB::tbb PkgConfig::TURBOJPEG PkgConfig::ZSTD ZLIB::ZLIB
                                          nlohmann_json::nlohmann_json)
target_link_libraries(landmesh_lib PRIVATE PROJ::proj)
landmesh_sanitize(landmesh_lib)
# meshoptimizer (Debian libmeshoptimizer-dev), when found: EXT_meshopt_compression in the glb writer.
find_path(MESHOPTIMIZER_INCLUDE_DIR meshoptimizer.h)
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer)
if(MESHOPTIMIZER_INCLUDE_DIR AND MESHOPTIMIZER_LIBRARY)
  target_include_directories(landmesh_lib PRIVATE ${MESHOPTIMIZER_INCLUDE_DIR})
  target_link_libraries(landmesh_lib PRIVATE ${MESHOPTIMIZER_LIBRARY})
  target_compile_definitions(landmesh_lib PUBLIC LANDMESH_HAVE_MESHOPTIMIZER=1)
endif()

add_executable(landmesh apps/landmesh/main.cpp apps/landmesh/keep_tile_buffers.cpp apps/landmesh/stop_on_signal.cpp)
target_link_libraries(landmesh PRIVATE landmesh_lib CLI11::CLI11)
landmesh_sanitize(landmesh)

if(LANDMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LANDMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LANDMESH_FUZZ)
  add_subdirectory(fuzz)
endif()

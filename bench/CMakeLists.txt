# Benchmarks (not tests): programs that print a human table and JSON lines.

# Inputs and references of bench/pipeline_bench.py (GDAL only): the
# real-surface mosaics, and hmm's heights and the errors of both meshes.
foreach(tool make_real_mosaic mesh_error)
  add_executable(${tool} ${tool}.cpp)
  target_link_libraries(${tool} PRIVATE GDAL::GDAL)
  target_compile_options(${tool} PRIVATE -Wall -Wextra)
endforeach()
# Preloaded by pipeline_bench.py --count-decodes: compressed blocks decoded per file.
add_library(decode_counter SHARED decode_counter.cpp)
target_link_libraries(decode_counter PRIVATE ${CMAKE_DL_LIBS})

# Only the benchmarks link meshoptimizer (Debian libmeshoptimizer-dev), the
# reference the simplifier is compared against.
find_path(MESHOPTIMIZER_INCLUDE_DIR meshoptimizer.h)
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer)
if(NOT MESHOPTIMIZER_INCLUDE_DIR OR NOT MESHOPTIMIZER_LIBRARY)
  message(WARNING "meshoptimizer not found (apt-get install libmeshoptimizer-dev): simplify_bench is not built")
  return()
endif()

add_executable(simplify_bench simplify_bench.cpp)
target_include_directories(simplify_bench PRIVATE ${MESHOPTIMIZER_INCLUDE_DIR})
target_link_libraries(simplify_bench PRIVATE landmesh_lib ${MESHOPTIMIZER_LIBRARY})
target_compile_definitions(simplify_bench PRIVATE LANDMESH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

find_package(GTest REQUIRED)
# Tests live beside the area they test: tests/<area>/<name>_test.cpp.
file(GLOB_RECURSE LANDMESH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(landmesh_tests ${LANDMESH_TEST_SOURCES})
# PROJ directly: the placement tests check landmesh's 3D Tiles against PROJ's
# own transformation, not against landmesh's frame code.
target_link_libraries(landmesh_tests PRIVATE landmesh_lib GTest::gtest GTest::gtest_main PROJ::proj)
target_include_directories(landmesh_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(landmesh_tests PRIVATE
  LANDMESH_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  LANDMESH_BINARY="$<TARGET_FILE:landmesh>")
add_dependencies(landmesh_tests landmesh)
if(MESHOPTIMIZER_INCLUDE_DIR AND MESHOPTIMIZER_LIBRARY)  # the glb tests decode meshopt streams
  target_include_directories(landmesh_tests PRIVATE ${MESHOPTIMIZER_INCLUDE_DIR})
endif()
landmesh_sanitize(landmesh_tests)
include(GoogleTest)
gtest_discover_tests(landmesh_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# Real third-party clients (glTF-Validator, three.js, view3dscene, assimp) on real runs: label `clients`.
add_subdirectory(clients)
# The cluster runbooks (Slurm for real, Kubernetes manifests parsed): label `cluster`.
add_subdirectory(cluster)

# The cluster runbooks for real (label `cluster`): a single-node Slurm
# cluster started by slurm_array_test.sh runs a 4-task job array of shards
# and the dependent finish job, compared byte for byte with a one-machine
# run; the Kubernetes manifests' index and volume wiring is parsed and
# checked. install_cluster_tools.sh installs slurm-wlm, munge and
# python3-yaml from Debian first. A test is SKIPPED (exit 77, reason
# printed) only outside CI, when the tools cannot be installed or the
# daemons need root; with CI set that is a failure.
#   ctest -L cluster
find_program(LANDMESH_BASH bash)
if(NOT LANDMESH_BASH)
  message(STATUS "cluster tests: no bash, not registered")
  return()
endif()
set(_here ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME cluster.install COMMAND ${LANDMESH_BASH} ${_here}/install_cluster_tools.sh)
set_tests_properties(cluster.install PROPERTIES LABELS cluster FIXTURES_SETUP landmesh_cluster_tools
                     SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
add_test(NAME cluster.slurm_array
         COMMAND ${LANDMESH_BASH} ${_here}/slurm_array_test.sh $<TARGET_FILE:landmesh> ${CMAKE_SOURCE_DIR})
set_tests_properties(cluster.slurm_array PROPERTIES LABELS cluster FIXTURES_REQUIRED landmesh_cluster_tools
                     SKIP_RETURN_CODE 77 TIMEOUT 400)
# python3 comes with python3-yaml; run through bash so that it is looked up after the install.
add_test(NAME cluster.kubernetes_manifests
         COMMAND ${LANDMESH_BASH} -c "exec python3 '${_here}/kubernetes_manifest_test.py' '${CMAKE_SOURCE_DIR}'")
set_tests_properties(cluster.kubernetes_manifests PROPERTIES LABELS cluster FIXTURES_REQUIRED landmesh_cluster_tools
                     SKIP_RETURN_CODE 77 TIMEOUT 60)

# Real third-party clients open real landmesh runs (label `clients`):
# Khronos glTF-Validator on the .glb tiles and their quantized / meshopt
# variants, glTF-Transform vs three.js VRMLLoader (each glb agrees with its
# wrl), three.js VRMLLoader on the .wrl tiles and scene.wrl, view3dscene rendering scene.wrl under Xvfb, assimp on
# the OBJ tiles, headless Chromium + three.js + 3DTilesRendererJS on
# tileset.json and index.html (LOD switch, containment, geographic place). install_clients.sh installs them (Debian + npm packages)
# into $LANDMESH_CLIENTS (default /tmp/landmesh-clients); a test is SKIPPED
# (exit 77, reason printed) only when they cannot be installed here, and
# FAILS when a client reports a problem.
#   ctest -L clients            # all of them
#   ctest -L clients -R town    # one run
find_program(LANDMESH_BASH bash)
if(NOT LANDMESH_BASH)
  message(STATUS "clients tests: no bash, not registered")
  return()
endif()
set(_here ${CMAKE_CURRENT_SOURCE_DIR})
# Writes the quantized / meshopt glb variants of a run's tiles (landmesh run writes plain glb).
add_executable(landmesh_glb_variants glb_variants.cpp)
target_link_libraries(landmesh_glb_variants PRIVATE landmesh_lib)
set(_outputs ${CMAKE_CURRENT_BINARY_DIR}/outputs)

add_test(NAME clients.install COMMAND ${LANDMESH_BASH} ${_here}/install_clients.sh)
set_tests_properties(clients.install PROPERTIES LABELS clients FIXTURES_SETUP landmesh_clients
                     SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)

# One landmesh run per scene, then each client on it.
function(landmesh_client_checks name)
  add_test(NAME clients.${name}.run
           COMMAND ${LANDMESH_BASH} ${_here}/make_outputs.sh --variants $<TARGET_FILE:landmesh_glb_variants>
                   $<TARGET_FILE:landmesh> ${_outputs}/${name} ${ARGN})
  set_tests_properties(clients.${name}.run PROPERTIES LABELS clients FIXTURES_SETUP landmesh_run_${name} TIMEOUT 600)
  foreach(client gltf glb-vs-vrml vrml view3dscene assimp)
    add_test(NAME clients.${name}.${client}
             COMMAND ${LANDMESH_BASH} ${_here}/check_outputs.sh --no-install --client ${client} ${_outputs}/${name})
    set_tests_properties(clients.${name}.${client} PROPERTIES LABELS clients SKIP_RETURN_CODE 77 TIMEOUT 600
                         FIXTURES_REQUIRED "landmesh_clients;landmesh_run_${name}")
  endforeach()
  # The browser check of tileset.json + index.html; the DSM gives the expected place.
  if(ARGV1 STREQUAL "synth")
    set(_tileset_opts --dsm ${_outputs}/${name}-input/dsm.tif --textured)
  else()
    set(_tileset_opts --dsm ${ARGV2})
    if(ARGC GREATER 3 AND NOT ARGV3 STREQUAL "-")
      list(APPEND _tileset_opts --textured)
    endif()
  endif()
  add_test(NAME clients.${name}.tileset
           COMMAND ${LANDMESH_BASH} ${_here}/check_outputs.sh --no-install --client tileset ${_tileset_opts}
                   ${_outputs}/${name}-3dtiles)
  set_tests_properties(clients.${name}.tileset PROPERTIES LABELS clients SKIP_RETURN_CODE 77 TIMEOUT 600
                       FIXTURES_REQUIRED "landmesh_clients;landmesh_run_${name}")
endfunction()

# Synthetic town, 1024 x 768 at 0.2 m, 4 x 3 tiles, textured.
landmesh_client_checks(town synth 1024 768 --tile-size 256)
# Real lidar beside the repository (absent in a user's clone): textured
# Bresse with nodata holes, untextured Montpellier.
set(_data ${CMAKE_SOURCE_DIR}/../shared/data)
if(EXISTS ${_data}/ign-bresse-village/dsm_050cm_holes.tif)
  landmesh_client_checks(bresse data ${_data}/ign-bresse-village/dsm_050cm_holes.tif
                         ${_data}/ign-bresse-village/ortho_rgb_050cm_filled.tif --tile-size 64 --overlap 4)
endif()
if(EXISTS ${_data}/ign-montpellier-centre/dsm_050cm_holes.tif)
  landmesh_client_checks(montpellier data ${_data}/ign-montpellier-centre/dsm_050cm_holes.tif - --tile-size 128)
endif()

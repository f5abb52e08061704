# Dependency lookup, one block per package. All come from Debian 12 packages
# installed by scripts/install_deps.sh.
find_package(GDAL CONFIG QUIET)
if(NOT GDAL_FOUND)
  find_package(GDAL REQUIRED)  # FindGDAL module shipped with CMake
endif()
find_package(TBB REQUIRED)
# libproj-dev: 3D Tiles placement (src/geo/georeference.cpp) and the tests
# that check it against PROJ directly. GDAL links PROJ already; landmesh
# calls it itself to choose transformations and name missing geoid grids.
find_package(PROJ CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)  # zlib1g-dev: preview.png, deflated in bands (FindZLIB module shipped with CMake)

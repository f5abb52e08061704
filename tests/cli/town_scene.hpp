// A small synthetic town written once per test binary, for the CLI tests
// that run landmesh on it many times.
#pragma once

#include <filesystem>
#include <string>

#include "landmesh/synth/town_generator.hpp"
#include "test_support.hpp"

namespace landmesh::test {

// Writes dsm.tif and ortho.tif of a width x height town (0.2 m pixels,
// `holeFraction` of the DSM as nodata) into a fresh tempDir(name).
inline std::filesystem::path writeTownScene(const std::string& name, int width, int height, int seed,
                                            double holeFraction = 0) {
  const std::filesystem::path d = tempDir(name);
  TownOptions o;
  o.width = width;
  o.height = height;
  o.seed = seed;
  o.holeFraction = holeFraction;
  EXPECT_TRUE(writeTownGeoTiffs(o, (d / "dsm.tif").string(), (d / "ortho.tif").string()).isOk());
  return d;
}

}  // namespace landmesh::test

// Deterministic synthetic town: a DSM and a matching RGB orthophoto of any
// size, for benchmarks, tests and the README's first command (real sample
// data cannot ship with the repository).
//
// The scene is a pure function of (options, pixel): rolling terrain, a street
// grid, blocks of houses with flat, gable and hip roofs, trees, and optional
// nodata holes. Any window can be rendered on its own, in any order, on any
// thread, and gives the same values as the whole raster, so the GeoTIFF
// writer streams strips and needs little memory even at 24480 x 11570.
#pragma once

#include <cstdint>
#include <string>

#include "landmesh/core/status.hpp"

namespace landmesh {

struct TownOptions {
  int64_t width = 2048;       // pixels (columns)
  int64_t height = 2048;      // pixels (rows)
  double pixelSize = 0.2;     // metres per pixel, square pixels
  uint64_t seed = 1;          // scene variation; same seed, same bytes
  double holeFraction = 0.0;  // approximate fraction of pixels set to nodata (0 = none)
  int epsg = 25832;           // CRS of the GeoTIFFs (default ETRS89 / UTM 32N, Bavaria)
  double west = 700000.0;     // CRS x of the raster's west edge
  double north = 5420000.0;   // CRS y of the raster's north edge
};

constexpr float kTownNodata = -9999.0f;

// Renders heights (metres) of the pixel window [x0, x0+w) x [y0, y0+h)
// (column x0 from the west edge, row y0 from the north edge) into `out`
// (w * h floats, row-major). Nodata holes get kTownNodata. Never fails.
void renderTownHeights(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, float* out);

// Renders the orthophoto of the same window into `rgb` (w * h * 3 bytes,
// row-major, interleaved R, G, B). Never fails.
void renderTownColors(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, uint8_t* rgb);

// Writes the DSM (1 band Float32, nodata -9999, tiled GeoTIFF) and the
// orthophoto (3 bands Byte, tiled GeoTIFF) through GDAL, in strips, with the
// geotransform and CRS of `options`. Returns kBadInput for impossible
// options and kRuntime naming the file when GDAL cannot create or write it.
Status writeTownGeoTiffs(const TownOptions& options, const std::string& dsmPath, const std::string& orthoPath);

}  // namespace landmesh

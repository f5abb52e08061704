// Deterministic synthetic town: a DSM and a matching RGB orthophoto of any
// size, for benchmarks, tests and the README's first command (real sample
// data cannot ship with the repository).
//
// The scene is a pure function of (options, pixel): rolling terrain, a street
// grid, blocks of houses with flat, gable and hip roofs, larger flat-roofed
// buildings, trees, gardens and parks, about 2.5 cm of sensor noise, and
// optional nodata holes. Any window can be rendered on its own, in any order,
// on any thread, and gives the same values as the whole raster, so the GeoTIFF
// writer streams strips and needs little memory even at 24480 x 11570.
//
// The scene is laid out in metres from the raster's north-west corner, so a
// different pixelSize shows the same town at another resolution, and west /
// north only georeference it. Pixel (col, row) samples the scene at its centre.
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
  double holeFraction = 0.0;  // approximate fraction of pixels set to nodata (0 = none), in [0, 0.5]
  int epsg = 25832;           // CRS of the GeoTIFFs (default ETRS89 / UTM 32N, Bavaria)
  double west = 700000.0;     // CRS x of the raster's west edge
  double north = 5420000.0;   // CRS y of the raster's north edge
};

constexpr float kTownNodata = -9999.0f;

// Renders heights (metres) of the pixel window [x0, x0+w) x [y0, y0+h)
// (column x0 from the west edge, row y0 from the north edge) into `out`
// (w * h floats, row-major). Nodata holes get kTownNodata. Windows may reach
// outside [0, width) x [0, height): the scene goes on. Never fails; large
// windows are rendered in parallel with oneTBB. With options that
// writeTownGeoTiffs rejects (e.g. pixelSize <= 0) the values are unspecified
// but memory-safe; holeFraction is clamped to [0, 0.5].
void renderTownHeights(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, float* out);

// Renders the orthophoto of the same window into `rgb` (w * h * 3 bytes,
// row-major, interleaved R, G, B). Holes in the DSM are filled here. Never fails.
void renderTownColors(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, uint8_t* rgb);

// What a pixel of the scene shows. For tests and for evaluation per class
// (e.g. error on roofs against error on open ground). Stable values.
enum class TownCover : uint8_t {
  kGround = 0,     // gardens, lawns, parks, paved yards
  kStreet = 1,     // carriageway, lane marks included
  kPavement = 2,   // pavements (sidewalks), a kerb above the street
  kFlatRoof = 3,   // flat roofs, their parapets and rooftop units
  kGableRoof = 4,  // two planes, ridge along the longer side
  kHipRoof = 5,    // four planes, ridge along the longer side
  kTree = 6,       // a crown higher than what is under it
};

// Renders the cover class (a TownCover value) of the same window into `cover`
// (w * h bytes, row-major). A nodata hole keeps the class of what lies under
// it. Never fails.
void renderTownCover(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, uint8_t* cover);

// Writes the DSM (1 band Float32, nodata -9999, tiled 256 x 256 GeoTIFF) and
// the orthophoto (3 bands Byte, RGB, pixel-interleaved, tiled 256 x 256)
// through GDAL, in strips of 256 rows, with geotransform
// [west, pixelSize, 0, north, 0, -pixelSize] and the CRS EPSG:`epsg`. Each file
// is written to `path + ".tmp"` and renamed when complete. An empty
// `orthoPath` writes the DSM only. Returns kBadInput for impossible options
// (width or height < 1, pixelSize <= 0, holeFraction outside [0, 0.5], an
// unknown EPSG code, an empty dsmPath) and kRuntime naming the file when GDAL
// cannot create or write it. Memory stays at a few strips whatever the size.
Status writeTownGeoTiffs(const TownOptions& options, const std::string& dsmPath, const std::string& orthoPath);

}  // namespace landmesh

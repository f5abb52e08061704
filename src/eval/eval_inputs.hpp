// Input adapters of the evaluator (private to eval/): the DSM reduced to the
// sampled grid, the orthophoto as 8-bit RGB, and a JPEG decoder. Every
// failure is a kBadInput Status naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "landmesh/core/raster_frame.hpp"
#include "landmesh/core/status.hpp"

namespace landmesh::eval {

// The DSM on the sampled grid: sampled pixel (i, j) covers original columns
// [i*s, min((i+1)*s, W)) and rows [j*s, min((j+1)*s, H)); its height is the
// mean of the valid original pixels of that block, NaN when there are none.
// Invalid: the band's nodata value, NaN, infinities.
struct SampledDsm {
  RasterFrame frame;          // W, H, s, pixel size
  double geo[6] = {0, 1, 0, 0, 0, -1};  // GDAL geotransform of the DSM
  int64_t Ws = 0, Hs = 0;
  std::vector<double> z;      // Ws * Hs, row 0 north
  std::vector<double> xs;     // Ws: centre x (raster frame, metres) per sampled column
  std::vector<double> ys;     // Hs: centre y per sampled row

  bool valid(int64_t i, int64_t j) const { return z[static_cast<size_t>(j * Ws + i)] == z[static_cast<size_t>(j * Ws + i)]; }
  double at(int64_t i, int64_t j) const { return z[static_cast<size_t>(j * Ws + i)]; }
};

// Reads `path` (band 1) strip by strip (s original rows at a time) into the
// sampled grid. North-up geotransforms only (no rotation terms).
Status readSampledDsm(const std::string& path, int64_t sampling, SampledDsm* out);

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row 0 top
  double geo[6] = {0, 1, 0, 0, 0, -1};  // GDAL geotransform (orthophoto only)
};

// Reads the orthophoto (bands 1-3 as RGB, or band 1 as grey) with GDAL.
Status readOrtho(const std::string& path, RgbImage* out);

// Decodes a JPEG file to RGB with TurboJPEG.
Status decodeJpegFile(const std::string& path, RgbImage* out);

}  // namespace landmesh::eval

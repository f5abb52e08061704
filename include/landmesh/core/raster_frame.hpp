// RasterFrame: how sampled pixel indices map to the raster frame (metres).
//
// The raster frame has its origin at the DSM's south-west corner: x metres
// east of the west edge, y metres north of the south edge (docs/contracts.md's OBJ
// frame; the absolute origin is [west, south, 0] in the DSM's CRS).
// A sampled pixel (col i, row j from the north) covers original columns
// [i*s, min((i+1)*s, W)) and rows [j*s, min((j+1)*s, H)); its vertex sits at
// the centre of that (possibly clipped) block. Every coordinate is computed
// from integers with one rounding so both tiles at a seam agree bit for bit.
#pragma once

#include <algorithm>
#include <cstdint>

namespace landmesh {

struct RasterFrame {
  int64_t W = 0, H = 0;      // original pixels
  int64_t s = 1;             // sampling rate
  double pixelW = 1.0;       // metres per original pixel, east
  double pixelH = 1.0;       // metres per original pixel, south (positive)

  // Centre of sampled column i (metres east of the west edge).
  double columnX(int64_t i) const { return static_cast<double>(i * s + std::min((i + 1) * s, W)) * (0.5 * pixelW); }
  // Centre of sampled row j (metres north of the south edge).
  double rowY(int64_t j) const {
    return static_cast<double>(2 * H - j * s - std::min((j + 1) * s, H)) * (0.5 * pixelH);
  }
  // West edge of sampled column i (i may be Ws: the east edge of the raster).
  double edgeX(int64_t i) const { return static_cast<double>(std::min(i * s, W)) * pixelW; }
  // North edge of sampled row j (j may be Hs: the south edge of the raster).
  double edgeY(int64_t j) const { return static_cast<double>(H - std::min(j * s, H)) * pixelH; }
  double widthMetres() const { return static_cast<double>(W) * pixelW; }
  double heightMetres() const { return static_cast<double>(H) * pixelH; }
};

}  // namespace landmesh

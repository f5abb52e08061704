// Step 1 of the method: tiling with overlap (equation (1) of Liu et al.).
//
// Units: the raster is W x H original pixels; the tile size C is in original
// pixels; the overlap mu and every rectangle below are in *sampled* pixels
// (sampling rate s: one sampled pixel covers an s x s block of original
// pixels, the last row/column block may be partial). Column 0 is the west
// edge, row 0 the north edge.
//
//   Cs = ceil(C/s), Ws = ceil(W/s), Hs = ceil(H/s),
//   Nw = ceil(Ws/Cs), Nh = ceil(Hs/Cs),
//   C0 = Cs + 2 mu  (regular window), C1 = Cs + mu (first/last window),
//   C2 = Ws - Cs (Nw-1) + mu (last column's window width),
//   C3 = Hs - Cs (Nh-1) + mu (last row's window height).
//
// Cores partition the sampled raster exactly. A window adds mu on every side
// that has a neighbour, clipped to the raster. A raster of a single tile has
// no overlap at all.
#pragma once

#include <cstdint>
#include <string>

#include "landmesh/core/status.hpp"

namespace landmesh {

struct TilingParams {
  int64_t tileSize = 512;  // C, original pixels (>= 1)
  int64_t overlap = 8;     // mu, sampled pixels (0 <= mu <= Cs / 2)
  int64_t sampling = 1;    // s, original pixels per sampled pixel (>= 1)
};

// A tile's position: row from the north edge, column from the west, from 0.
struct TileKey {
  int64_t row = 0;
  int64_t col = 0;
  friend bool operator==(const TileKey&, const TileKey&) = default;
  std::string name() const { return std::to_string(row) + "_" + std::to_string(col); }
};

// Half-open rectangle [x0, x1) x [y0, y1) of pixel indices.
struct PixelRect {
  int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int64_t width() const { return x1 - x0; }
  int64_t height() const { return y1 - y0; }
  friend bool operator==(const PixelRect&, const PixelRect&) = default;
};

struct TilePlan {
  // Inputs.
  int64_t W = 0, H = 0;  // raster size, original pixels
  TilingParams params;
  // Equation (1).
  int64_t Cs = 0, Ws = 0, Hs = 0, Nw = 0, Nh = 0, C0 = 0, C1 = 0, C2 = 0, C3 = 0;

  int64_t tileCount() const { return Nw * Nh; }
  TileKey keyOf(int64_t index) const { return {index / Nw, index % Nw}; }
  int64_t indexOf(TileKey k) const { return k.row * Nw + k.col; }

  bool hasWest(TileKey k) const { return k.col > 0; }
  bool hasEast(TileKey k) const { return k.col + 1 < Nw; }
  bool hasNorth(TileKey k) const { return k.row > 0; }
  bool hasSouth(TileKey k) const { return k.row + 1 < Nh; }

  // The tile's core in sampled pixels (cores partition [0,Ws) x [0,Hs)).
  PixelRect core(TileKey k) const;
  // The core plus `mu` sampled pixels on each side with a neighbour,
  // clipped to the sampled raster (equation (1)'s window).
  PixelRect window(TileKey k) const;
  // The window actually meshed: like window() but with at least one pixel
  // of overlap on every side with a neighbour, so that the grid cell that
  // straddles a core boundary exists and can be cut (matters for mu = 0).
  PixelRect meshWindow(TileKey k) const;
  // A sampled rectangle converted to original pixels (clipped to W x H).
  PixelRect toOriginal(const PixelRect& sampled) const;
};

// Computes the plan. Returns kBadInput naming the option when W or H < 1,
// C < 1, s < 1, mu < 0, or mu > Cs / 2 (overlap larger than half a tile).
Status makeTilePlan(int64_t W, int64_t H, const TilingParams& params, TilePlan* out);

}  // namespace landmesh

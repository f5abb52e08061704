// Levels of detail for 3D Tiles: a parent tile made from its 2 x 2 children.
//
// Level 0 is the run's tiles; the tile (r, c) of level L + 1 has the
// children (2r + dr, 2c + dc) of level L (those inside the raster). Its
// core is the union of theirs, its sampled pixel i is their pixel 2i (so
// level L's heights are the DSM pixels 2^L i, 2^L j: real heights at their
// real places, which the children's meshes already fit), its texture is
// theirs at half resolution.
//
// Each finished tile hands its parent a LodPiece (its final mesh, its
// heights and texture already reduced to the parent's resolution); the
// parent welds the children's meshes along their shared seams, simplifies
// its border lines (border_lines.hpp: the same decision as its neighbour's),
// simplifies the interior with the border locked under a vertical bound
// twice the children's, and restores that bound where the border
// simplification raised the error (refine_vertical_error.hpp).
//
// Frame and units: the raster frame (metres); pixel indices are sampled
// pixels of the tile's own level. Kernels: no exceptions except allocation
// failure, no I/O.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/vertical_error.hpp"
#include "landmesh/lod/border_lines.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// What a finished tile of level L gives its parent (level L + 1).
struct LodPiece {
  TileKey key;       // in level L's plan
  TileMesh mesh;     // the tile's final (stitched) mesh
  Rect core;         // the tile's core (metres)
  // The parent's sampled pixels [px0, px0 + pw) x [py0, py0 + ph) (level
  // L + 1 indices) whose pixel (2i, 2j) of level L lies in this tile's
  // core: their heights (NaN = nodata, row-major) and pixel centres.
  int64_t px0 = 0, py0 = 0;
  int pw = 0, ph = 0;
  std::vector<float> z;
  std::vector<double> xs, ys;
  // The tile's texture at half resolution (row 0 north), covering `core`;
  // empty when untextured.
  std::vector<uint8_t> rgb;
  int tw = 0, th = 0;
};

// Builds the piece of a finished tile. `grid` holds the tile's heights,
// its column 0 / row 0 being the level's sampled pixel (gridX0, gridY0);
// `core` is the tile's core in the level's sampled pixels (inside the grid).
// `rgb` (tw x th, may be null) is the tile's texture over `coreGround`.
LodPiece makeLodPiece(TileKey key, TileMesh mesh, const HeightGrid& grid, int64_t gridX0, int64_t gridY0,
                      const PixelRect& core, const Rect& coreGround, const uint8_t* rgb, int tw, int th);

// An RGB image (row 0 at the top) at half resolution: ceil(w/2) x ceil(h/2),
// each texel the mean of the (up to 2 x 2) texels it covers.
std::vector<uint8_t> halveImage(const uint8_t* rgb, int w, int h, int* outW, int* outH);

struct LodParentSpec {
  PixelRect core;              // the parent's core, sampled pixels of its level
  Rect coreGround;             // the same in metres
  bool west = false, east = false, north = false, south = false;  // a parent of the same level lies beyond
  double maxError = 1.0;       // vertical bound of the level (metres)
  int textureW = 0, textureH = 0;  // 0: untextured
  SimplifyOptions simplify;    // options of the run; maxError and the border rule are set here
};

struct LodParent {
  TileMesh mesh;
  HeightGrid grid;                // the parent's sampled heights (its core)
  std::vector<uint8_t> rgb;       // textureW x textureH, empty when untextured
  int64_t trianglesMerged = 0;    // the children's triangles
  VerticalError error;            // final mesh against `grid`
  BorderLineStats border;
  int64_t refined = 0;            // points the bound restoration inserted
  int64_t unfixable = 0;          // violations it found at existing vertices (error may exceed the bound there)
};

// The parent of `children` (1 to 4 pieces, in any order; sorted here by
// key so the result does not depend on their arrival).
LodParent buildLodParent(std::vector<const LodPiece*> children, const LodParentSpec& spec);

// The lines of a parent's four sides: its core boundary where a neighbour
// of the same level lies beyond (both parents then use the same value), the
// mesh's own extreme coordinate on the raster's outer border (where the
// mesh stops at the outermost pixel centres).
std::vector<SeamLine> lodBorderLines(const TileMesh& mesh, const Rect& coreGround, bool west, bool east, bool north,
                                     bool south);

// Welds the meshes of several tiles into one: vertices with identical
// coordinates (the stitched seams) become one. Colours are dropped.
TileMesh weldMeshes(const std::vector<const TileMesh*>& meshes);

}  // namespace landmesh

// Structured pre-decimation of a tile window's grid mesh (the paper's
// "contracts many pairs per pass" for the large planar areas, III.C):
// a right-triangulated irregular network (RTIN, the bintree hierarchy of
// Evans, Kirkpatrick, Townsend 2001 "Right-triangulated irregular networks",
// as in mapbox/martini) built bottom-up over power-of-two blocks of the
// window, with an exact error per bintree triangle instead of martini's
// midpoint estimate, so the result is a valid, conforming triangulation
// whose vertical error is bounded by construction. The exact collapse heap
// (collapse_heap.hpp) then continues from this coarse mesh.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct PredecimateOptions {
  // Every valid pixel centre of the window under an emitted triangle is
  // within `bound` metres (vertically) of that triangle's plane.
  double bound = 0.1;
  // When > 0 and the mesh has colours: a bintree triangle is also split when
  // the colour of a pixel under it differs from the colour interpolated
  // linearly between its corners by more than this, in one channel ([0,1]).
  double colorTolerance = 0.0;
  // Largest block side, in pixel intervals (a power of two).
  int maxBlock = 256;
};

struct PredecimateStats {
  int64_t blocks = 0;       // power-of-two blocks with all corners valid
  int64_t rawCells = 0;     // cells touching nodata, copied from the grid mesh
  int64_t exactPixelVisits = 0;
};

// Writes to `out` a coarser version of `gridMesh` (which must be
// buildGridMesh(grid): one vertex per valid pixel centre in row-major
// order): a triangulation of the
// same footprint: vertices are a subset of the grid vertices (positions and
// colours unchanged, renumbered in the same order), triangles counter-
// clockwise seen from above, no T-junction (edge-conforming), the covered
// pixel centres and the projected area exactly those of the grid mesh, every
// vertex of the window border and of every hole boundary kept. Cells that
// touch a nodata pixel keep the grid mesh's triangles. Every valid pixel
// centre covered by an emitted triangle (on its closed footprint) is within
// options.bound of it (bound = infinity: the coarsest such mesh, two
// triangles per block, no pixel visited). Returns false (and leaves `out` alone) when the
// mesh is not the grid mesh of `grid` or the window is too small or too
// large (side > 65535). Deterministic; never throws except on allocation
// failure.
// When `kept` is given, (*kept)[v] is the grid mesh vertex of out vertex v.
bool predecimateGridMesh(const HeightGrid& grid, const TileMesh& gridMesh, TileMesh* out,
                         const PredecimateOptions& options, PredecimateStats* stats = nullptr,
                         std::vector<uint32_t>* kept = nullptr);

// predecimateGridMesh(grid, buildGridMesh(grid), ...), the same output
// bytes, without building the grid mesh.
bool predecimateGrid(const HeightGrid& grid, TileMesh* out, const PredecimateOptions& options,
                     PredecimateStats* stats = nullptr, std::vector<uint32_t>* kept = nullptr);

}  // namespace landmesh

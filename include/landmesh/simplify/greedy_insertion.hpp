// Bulk stage of step 3 for the large planar areas (the paper's "many pairs
// per pass", III.C), done from the other end: instead of contracting the
// full grid mesh, start from the coarsest conforming triangulation of the
// window (two triangles over its corners, or per start block; with nodata,
// two triangles per power-of-two block and the grid mesh's own cells next
// to nodata) and
// insert, one at a time, the pixel centre farthest from the surface (in a
// triangle of over 1024 pixels, the farthest on every fourth row and
// column when that one is over the bound) (Garland & Heckbert 1995, "Fast polygonal approximation of terrains and
// height fields"; as in hmm and delatin), keeping the triangulation
// Delaunay in the pixel lattice except at height steps (walls, see
// stepTolerance), where the diagonal that runs along the step is kept
// instead of the Delaunay one that crosses it. Flat ground and flat roofs
// never get a vertex they do not need, so the cost is a few scans of each
// pixel instead of a collapse per grid vertex. The exact collapse heap
// (collapse_heap.hpp) then continues from this mesh.
//
// Frame and units: the raster frame of core/mesh.hpp (metres); topology is
// decided exactly on the integer pixel lattice (column, row).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct GreedyInsertionOptions {
  // Stop when every valid pixel centre under the mesh is within `bound`
  // metres (vertically) of the triangle it lies in (closed triangles).
  double bound = 0.5;
  // When > 0: stop as well when the mesh has this many triangles (the
  // bound is then not met where the budget ran out first).
  int64_t maxTriangles = 0;
  // When > 0: stop as well when the insertions have added this many
  // triangles to the start triangulation.
  int64_t maxAddedTriangles = 0;
  // The bound does not stop the insertions before the mesh has this many
  // triangles (a triangle budget to reach even below the bound).
  int64_t minTriangles = 0;
  // Height steps (metres; infinity: plain Delaunay). After an insertion, the
  // edge (a, b) of a triangle around the new vertex P, with d across it,
  // may be flipped to (P, d) when the quadrilateral is strictly convex. Let
  // steeper = |z_P - z_d| - |z_a - z_b| (vertex heights). The Delaunay flip
  // (d inside the circle through a, b, P) is refused when steeper >
  // stepTolerance: the new diagonal would cross a step, a wall, that the
  // old one runs along. A flip is made even where the edge is Delaunay when
  // steeper < -stepTolerance: the old diagonal crosses a step that the new
  // one runs along (up to kMaxStepFlipDepth flips outwards from P, so that
  // the legalisation ends: below that depth only Delaunay flips, a finite
  // sequence). Along a wall the Delaunay triangles cross it and take a
  // vertex every few pixels of it; the long thin triangles on either side
  // of it need none. Any choice keeps the bound (every triangle that
  // changes is rescanned). The simplifier passes greedyStepTolerance(bound)
  // (stage_schedule.hpp).
  double stepTolerance = std::numeric_limits<double>::infinity();
  static constexpr int kMaxStepFlipDepth = 8;
  // When given (metres, descending): the insertions record, in
  // GreedyInsertionStats::curveTriangles, the mesh's triangle count when
  // the largest remaining error first fell to or below each of these.
  const std::vector<double>* curveBounds = nullptr;
  // When > 0 (pixels; a power of two): the insertions start from a lattice
  // of blocks of this side (two triangles per block, the last row and
  // column of blocks clipped to the window) instead of two triangles over
  // the window's corners, and a window with nodata from the RTIN with
  // blocks of at most this side. The first insertions then stay inside
  // their block, so a change of the heights moves only the vertices near
  // it, not those along the far borders of the window.
  int startBlock = 0;
};

struct GreedyInsertionStats {
  int64_t startTriangles = 0;  // the coarsest triangulation
  int64_t insertions = 0;
  int64_t flips = 0;           // edge flips (Delaunay and step flips)
  int64_t stepFlips = 0;       // flips of Delaunay edges across a step (stepTolerance)
  int64_t refusedFlips = 0;    // Delaunay flips refused at a step
  int64_t pixelVisits = 0;     // pixel centres interpolated by the scans
  // Metres: the largest remaining pixel error measured by the scans (where
  // maxTriangles stopped the insertions, a lower bound: the largest
  // triangles' scans are sampled, see greedy_insertion.cpp).
  double maxError = 0;
  // One per options.curveBounds entry: the triangles at that error, -1
  // where the insertions stopped before it (maxTriangles, or the bound).
  std::vector<int64_t> curveTriangles;
};

// Writes to `out` a triangulation of the footprint of `gridMesh` (which must
// be buildGridMesh(grid)) whose vertices are a subset of the grid mesh's
// (positions and colours unchanged, in the same order; (*kept)[v] is the
// grid mesh vertex of out vertex v when `kept` is given): triangles
// counter-clockwise seen from above, never degenerate, edge-conforming (no
// T-junction), every vertex of the window's corners and of every hole
// boundary kept, the covered pixel centres exactly those of the grid mesh,
// and (unless maxTriangles stopped it) every covered valid pixel centre
// within options.bound of its triangle. Returns false and leaves `out`
// alone when the mesh is not the grid mesh of `grid`, the window is smaller
// than 3 x 3 or larger than 65535, its pixel centres are not evenly
// spaced (a clipped last block when sampling), or options.bound is under
// 0.1 micrometre (below that its errors are rounding): the caller then
// simplifies another way. Deterministic; never throws except on allocation failure.
bool greedyInsertionMesh(const HeightGrid& grid, const TileMesh& gridMesh, TileMesh* out,
                         const GreedyInsertionOptions& options, GreedyInsertionStats* stats = nullptr,
                         std::vector<uint32_t>* kept = nullptr);

// greedyInsertionMesh(grid, buildGridMesh(grid), ...), the same output
// bytes, without building the grid mesh (about 30 bytes per pixel less).
bool greedyInsertionFromGrid(const HeightGrid& grid, TileMesh* out, const GreedyInsertionOptions& options,
                             GreedyInsertionStats* stats = nullptr, std::vector<uint32_t>* kept = nullptr);

}  // namespace landmesh

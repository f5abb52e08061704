// Step 3 of the method: simplification of one tile window's grid mesh with
// the improved quadric error metric of Liu et al. (Garland & Heckbert 1997
// edge collapse; colour in the metric as Garland & Heckbert 1998 / Hoppe
// 1999), every collapse checked exactly against the pixels.
//
// The stages (stage_schedule.hpp decides which run, simplify_tile.cpp runs
// them):
// 1. the bulk stage: the grid mesh is replaced by a coarse mesh within the
//    bound, built by greedy insertion from the coarse end
//    (greedy_insertion.hpp), so that flat ground and roofs never cost a
//    collapse per pixel (the role of the paper's planar-region bucket
//    queue, planar_buckets.hpp, which runs in windows too small for a bulk
//    stage, and in the paper's own method, kPaper);
// 2. the exact collapse heap (collapse_heap.hpp) on what is left, mostly
//    complex objects, each collapse checked against the pixels under the
//    triangles it changes (vertical_check.hpp);
// 3. error-driven edge flips (edge_flips.hpp), then the heap again from the
//    flipped vertices;
// 4. the least-squares height refit (height_refit.hpp).
// The mesh and its rules (borders, holes) are tile_topology.hpp's.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <limits>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// Which strategy runs. kImproved (the default) is the method above;
// kPlainHeap is plain Garland-Heckbert 1997 (one heap over every edge of
// the grid mesh, geometry only, no bulk stage, no flips, no refit), the
// reference the benchmark compares against. kGreedy is the bulk stage
// alone (greedy insertion): the same maxError bound in a fraction of the
// time, with several times the triangles, window-border vertices only at
// the corners and where inserted, no colour in the error; with ratio it
// inserts until the target. Where greedy insertion cannot run (unevenly
// spaced centres, windows under 3 x 3, !bordersSlide) kGreedy falls back to
// kImproved. kPaper is the seed paper's own step 3 on the grid mesh
// (paper_simplify.hpp: segmentation, the bucket queue over planar regions,
// the exact heap with colour for complex objects; no bulk stage, flips or
// refit); with !bordersSlide (a mesh that is not a grid mesh) it falls back
// to kImproved. All keep every guarantee of simplifyTile and honour
// maxError / ratio.
enum class SimplifyMethod { kImproved, kPlainHeap, kGreedy, kPaper };

// Where the bulk stage runs (kImproved): kAuto in windows of at least
// kBulkMinPixels pixels (stage_schedule.hpp); kOff never, the heap starts
// from the mesh handed in (3D Tiles parents, whose mesh is the welded
// children, not a grid mesh); kAlways in every window (the fuzzer's small
// windows then take the path large ones take).
enum class BulkStage { kAuto, kOff, kAlways };

struct SimplifyOptions {
  static constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  // Upper bound (metres) on the vertical distance between the simplified
  // surface and the height of every valid sampled pixel centre of the window
  // that the grid mesh covers: |z_mesh(x_i, y_j) - z_ij| <= maxError for
  // every such pixel, checked exactly on every collapse (not estimated).
  // Used when ratio == 0.
  double maxError = 0.5;
  // When > 0: stop when the triangle count reaches ratio * input triangles
  // (maxError is then not a bound; the collapses are still ordered so that
  // the vertical error grows as slowly as possible).
  double ratio = 0.0;
  // Ratio mode: the part of the window the caller keeps (metres, the raster
  // frame; the pipeline passes the tile's core, which the cut keeps). The
  // target is then ratio * the grid triangles whose centroid lies in it
  // (x in [xmin, xmax), y in (ymin, ymax]: the pipeline's triangles_in of
  // the tile), and the count held against it estimates the triangles the
  // tile ends with (kCrossingTriangleWeight, tile_topology.hpp). Unbounded
  // (the default): every triangle counts 1 against ratio * all grid
  // triangles.
  Rect ratioRegion{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  // Ratio mode with a budget shared over the raster (ratio_budget.hpp; the
  // pipeline sets both, 0 leaves the tile's own share above): the target
  // (triangles counted as ratioRegion says) and the vertical bound (metres)
  // the heap runs at first and the bulk stage is sized from.
  int64_t budgetTriangles = 0;
  double budgetBound = 0;
  // Weight of the colour term, in metres per unit of RGB distance (colour in
  // [0,1] per channel): a colour change of 1 costs as much as a height
  // deviation of colorWeight metres in the collapse priority. 0 disables
  // colour. Ignored when the mesh has no colours. Never loosens maxError.
  double colorWeight = 1.0;
  SimplifyMethod method = SimplifyMethod::kImproved;
  // When false, every mesh boundary vertex is locked: window-border
  // vertices do not slide along their border line, nor do hole-outline
  // vertices go (3D Tiles parents, whose border is simplified beforehand,
  // see lod/border_lines.hpp).
  bool bordersSlide = true;
  // Hole outlines (with bordersSlide, evenly spaced centres): besides the
  // vertices where an outline runs straight, a corner bent into the hole
  // goes when the triangle it cuts off holds no pixel centre but its own
  // three vertices (the mesh then grows into the hole by that triangle,
  // less than a pixel wide, covering no nodata centre). False keeps the
  // outline polygon exactly.
  bool cutHoleCorners = true;
  // Corners are cut only where the triangle lies strictly inside this
  // rectangle (metres, the raster frame). The pipeline passes the tile's
  // core: two neighbour windows then keep the grid mesh's outline along
  // the cut line between them, and their holes meet there exactly.
  Rect cutHoleCornersInside{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  // The lines the caller will cut the result along (the pipeline passes
  // the tile's core; unbounded: none). A placement off the pixel lattice
  // closer than kCutLineSnapPixels (collapse_heap.hpp) to one of them is
  // moved onto it, then checked like any placement.
  Rect cutLines{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  BulkStage bulkStage = BulkStage::kAuto;
  // The height refit moves the interior and hole-outline vertices and, with
  // bordersSlide, the other locked vertices off the window border (hole
  // corners; x, y stay, so the footprint and the holes do). Window-border
  // vertices (and, without bordersSlide, every boundary vertex) keep their
  // heights unless refitBorderHeights: a 3D Tiles parent's border is shared
  // with its neighbour; a leaf tile's window border lies in the overlap
  // (cut away; meshWindow keeps at least one pixel of it) or on the
  // raster's edge, so the pipeline sets it.
  bool refitBorderHeights = false;
};

struct SimplifyStats {
  int64_t trianglesIn = 0;
  int64_t trianglesOut = 0;
  int64_t planarVertices = 0;     // vertices in planar regions (segmentation)
  int64_t bucketCollapses = 0;    // collapses made by the bucket queue passes
  int64_t heapCollapses = 0;      // collapses made by the exact heap
  int64_t bucketPasses = 0;       // bucket queue runs (one per stage with planar vertices)
  int64_t bucketSteps = 0;        // buckets drained (a step contracts every pair of its bucket it can)
  int64_t rejectedByError = 0;    // collapses refused by the exact vertical check
  int64_t trianglesAfterPredecimation = 0;  // the bulk stage's mesh; 0 when the heap did not start from one
  int64_t edgeEvaluations = 0;    // exact-heap edge evaluations (cost + flip test of every placement)
  int64_t pixelChecks = 0;        // pixel centres interpolated by the exact vertical checks
  int64_t edgeFlips = 0;          // error-driven edge flips
  int64_t witnessRejects = 0;     // collapses refused by a remembered pixel, without a scan
  int64_t placementFallbacks = 0; // heap collapses at a placement other than the cheapest (which failed the bound)
  // Thread CPU seconds per phase (diagnostics: not deterministic).
  double predecimateSeconds = 0, setupSeconds = 0, bucketSeconds = 0, heapSeconds = 0, flipSeconds = 0;
};

// Simplifies the grid mesh `gridMesh` (as built by buildGridMesh(grid)) of
// the window `grid`. Guarantees: no triangle of the result flips or becomes
// thinner than 1e-4 pixel seen from above; vertices on the window's border
// lines (x == grid.xs.front()/back(), y == grid.ys.front()/back()) stay on
// the same line(s) (corners stay put; with !bordersSlide every mesh boundary
// vertex stays put); nodata holes stay holes: the covered pixel centres
// (valid and nodata) are exactly those of the grid mesh, and the footprint
// only grows, into holes, by triangles holding no pixel centre but their
// corners (see cutHoleCorners); nothing overlaps seen from above; in error
// mode every covered valid pixel centre is within maxError of the result.
// Deterministic: the same input gives the same output bytes on any thread.
// Never throws except on allocation failure.
TileMesh simplifyTile(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                      SimplifyStats* stats = nullptr);

// simplifyTile(grid, buildGridMesh(grid), options, stats), the same output
// bytes, without building the grid mesh wherever the bulk stage runs (it
// reads the grid mesh from the grid): about 30 bytes per pixel less memory.
// The mesh is built where the heap must start from it: windows under
// kBulkMinPixels, the plain heap, a bulk stage with fewer triangles than
// the ratio target.
TileMesh simplifyGrid(const HeightGrid& grid, const SimplifyOptions& options, SimplifyStats* stats = nullptr);

}  // namespace landmesh

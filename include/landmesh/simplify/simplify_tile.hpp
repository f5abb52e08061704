// Step 3 of the method: simplification of one tile window's grid mesh with
// the improved quadric error metric of Liu et al. (Garland & Heckbert 1997
// edge collapse; colour in the metric as Garland & Heckbert 1998 / Hoppe
// 1999). The bulk of flat ground and roofs is handled first, in one pass
// over the pixels (greedy insertion from the coarse end, see
// greedy_insertion.hpp: the role of the paper's planar-region bucket queue,
// which only runs where there is no bulk stage); the exact heap then works
// on what is left, mostly complex objects.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <limits>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// Which strategy runs. kImproved (the default) is the paper's method;
// kPlainHeap is plain Garland-Heckbert 1997 (one heap over every edge,
// geometry only, no segmentation, no staged error bounds) kept as the
// reference the benchmark compares against. kGreedy is the bulk stage alone
// (greedy insertion, greedy_insertion.hpp): the same maxError bound in a
// fraction of the time, with several times the triangles (town 512^2 at
// 0.5 m: 5.8 k instead of 1.8 k triangles, 3.5 times as fast), window-border
// vertices only at the corners and where inserted, no colour in the error;
// with ratio it inserts until the target. Where greedy insertion cannot run
// (unevenly spaced centres, windows under 3 x 3, !bordersSlide) kGreedy
// falls back to kImproved. All keep every invariant of simplifyTile (no
// flip, borders, holes) and honour maxError / ratio.
enum class SimplifyMethod { kImproved, kPlainHeap, kGreedy };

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
  // tile ends with: 1 per triangle inside the closed rectangle,
  // kRatioCrossingWeight per triangle with corners on both sides of it (the
  // cut keeps one or two pieces of it, stitching splits it at the
  // neighbour's seam points), 0 outside. Unbounded (the default): every
  // triangle counts 1 against ratio * all grid triangles.
  Rect ratioRegion{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  static constexpr int kRatioCrossingWeight = 3;
  // Weight of the colour term, in metres per unit of RGB distance (colour in
  // [0,1] per channel): a colour change of 1 costs as much as a height
  // deviation of colorWeight metres in the collapse priority. 0 disables
  // colour. Ignored when the mesh has no colours. Never loosens maxError.
  double colorWeight = 1.0;
  // Segmentation (paper, III.C): a pixel is planar when every second
  // difference of heights through it (rows, columns, both diagonals) is at
  // most planarTolerance metres; 4-connected planar pixels form a planar
  // region when there are at least minPlanarRegion of them. Planar regions
  // go through the bucket queue, the rest (complex objects) through the heap.
  double planarTolerance = 0.15;  // metres
  int minPlanarRegion = 64;       // pixels
  SimplifyMethod method = SimplifyMethod::kImproved;
  // When false, every mesh boundary vertex is locked: window-border
  // vertices do not slide along their border line, nor do hole-outline
  // vertices go (where the outline runs straight or a corner is cut, see
  // cutHoleCorners) (3D Tiles parents, whose border is
  // simplified beforehand, see lod/border_lines.hpp).
  bool bordersSlide = true;
  // Hole outlines (with bordersSlide, evenly spaced centres): besides the
  // vertices where an outline runs straight, a corner bent into the hole
  // goes when the triangle it cuts off holds no pixel centre but its own
  // three vertices (the mesh then grows into the hole by that triangle,
  // less than a pixel wide, covering no nodata centre). False keeps the
  // outline polygon exactly. (Ratio 0.5 %: Montpellier with holes RMSE
  // 2.945 -> 2.476 m; Bresse with holes 966 -> 908 triangles; max-error
  // 0.5 m: -0.3 to -1.3 % triangles.)
  bool cutHoleCorners = true;
  // Corners are cut only where the triangle lies strictly inside this
  // rectangle (metres, the raster frame). The pipeline passes the tile's
  // core: two neighbour windows then keep the grid mesh's outline along
  // the cut line between them, and their holes meet there exactly.
  Rect cutHoleCornersInside{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  // The lines the caller will cut the result along (the pipeline passes
  // the tile's core; unbounded: none). A placement off the pixel lattice
  // (the quadric's optimum, a midpoint) closer than kCutLineSnapPixels
  // pixels to one of them, across it, is moved onto it (then checked like
  // any placement): a vertex a few micrometres beside a cut line would
  // otherwise give a cluster of seam points nanometres apart and, once the
  // neighbour's points are stitched in, slivers (24480 x 11570 town in
  // session 11: one triangle of 6e-13 m^2 beside x = 2764.8 m).
  Rect cutLines{-kUnbounded, -kUnbounded, kUnbounded, kUnbounded};
  static constexpr double kCutLineSnapPixels = 0.01;
  // Bulk stage (kImproved only): before the heap, the grid mesh is replaced
  // by a coarse mesh whose vertical error is at most predecimateFraction *
  // maxError (error mode) or predecimateRatioError metres (ratio mode, where
  // it goes on below that error until it has the target's triangles): by
  // greedy insertion from the coarsest triangulation (greedy_insertion.hpp)
  // where the pixel centres are evenly spaced, otherwise by the exact-error
  // RTIN (rtin_predecimate.hpp; its colours also stay within
  // predecimateColorTolerance of linear interpolation in ratio mode with
  // colour). Windows of fewer than predecimateMinPixels pixels skip it.
  // (Town 512^2: at 0.5 m 5.3k -> 3.3k triangles and 1.3x faster than the
  // RTIN at 0.25 m; at 0.5 % RMSE 0.44 -> 0.18 m, max 3.2 -> 1.6 m.)
  // predecimateRatioError 0.75 -> 1.0 m in session 11, with the heap trying
  // every placement: at 0.5 % RMSE Bresse 1.215 -> 1.151 m, Montpellier
  // 2.229 -> 2.146, Montpellier filled 1.986 -> 1.946, Bresse filled 0.990
  // -> 1.015, town 0.074 -> 0.108; the real DSMs 1.4-1.6 times as fast.
  // Ratio mode's heap stages run at this bound and its doublings (0.8, 1.6,
  // 3.2, ... m): the first at the bulk stage's own bound, where the plans'
  // unchanged triangles need no check. 1.0 -> 0.8 m in session 15 (without
  // the bulk flip passes; the stages were then 0.05 m doubled, 0.8 m one of
  // them, 1.0 m not: a first stage at 0.8 m over a mesh up to 1.0 m off).
  // At 0.5 % the town 0.056 -> 0.040 s,
  // RMSE 0.107 -> 0.097 m, max 1.38 -> 0.96 m; Bresse 1.157 -> 1.154,
  // Bresse filled 1.121 -> 1.054, Montpellier 2.160 -> 2.249, Montpellier
  // filled 1.925 -> 1.970 m, each 2-6 % faster; at 0.2 / 1 / 2 % the RMSE
  // -11 .. +6 % and the time -7 .. +10 %; the 6000 x 6000 town end to end
  // at 0.5 % 5.90 -> 5.54 s (RMSE 0.154 both), at 1 % RMSE 0.083 -> 0.077 m.
  // (0.4 and 0.6 m: the town's RMSE 0.061 / 0.067 m but the real DSMs 1.4-1.7
  // times as slow; 1.6 m: the town at 0.137 m.)
  // Greedy insertion's height steps (GreedyInsertionOptions::stepTolerance)
  // at greedyStepFactor times the bulk stage's bound (kGreedy: maxError, or
  // predecimateRatioError with ratio), and at least greedyStepMinimum
  // metres (a wall, not a few centimetres of noise: at 0.01 m, 4 x bound
  // alone gave the real DSMs 2.6-6.6 % more triangles than a Delaunay bulk
  // mesh, with the 1 m floor -0.5 .. +0.4 %; the default's 2 m and ratio
  // mode's 3.2 m are above it); factor 0 or infinity: a Delaunay bulk mesh.
  // On the town most of the Delaunay bulk mesh's vertices sat along walls
  // (4516 of 5761 at 0.5 m), which the heap then removed again. Town 512^2,
  // session 16, Delaunay -> 4: at 0.5 m the bulk mesh 5761 -> 2935
  // vertices, the result 2257 -> 1849 triangles, RMSE 0.107 -> 0.090 m, the
  // step 0.061 -> 0.035 s; at 0.2 m 6257 -> 5569 triangles, at 1 m 2167 ->
  // 1748. The real DSMs at 0.5 m within a few percent either way (Bresse
  // 4274 -> 4237, Bresse filled 3797 -> 3931, Montpellier 18284 -> 18001,
  // Montpellier filled 18303 -> 18356 triangles), 2-9 % faster. At 0.5 %,
  // with ratio mode's flip rounds off as well (ratioFlipCycles): RMSE town
  // 0.097 -> 0.086, Bresse 1.154 -> 1.199, Bresse filled 1.054 -> 0.994,
  // Montpellier 2.249 -> 2.178, Montpellier filled 1.970 -> 1.965 m, the
  // town 0.041 -> 0.022 s. Factors 2 / 3 / 6 at 0.5 m: town 1831 / 1791 /
  // 1865 triangles, Bresse filled 4167 / 3987 / 3814, Montpellier filled
  // 19105 / 18490 / 18184. (Refusing the steeper Delaunay flips only,
  // without the flips across steps: town 1979 triangles in 0.043 s.)
  double greedyStepFactor = 4.0;
  double greedyStepMinimum = 1.0;  // metres
  bool predecimate = true;
  int64_t predecimateMinPixels = 128 * 128;
  double predecimateFraction = 1.0;
  double predecimateRatioError = 0.8;       // metres
  double predecimateColorTolerance = 0.15;  // per RGB channel, [0, 1]
  // Error-driven edge flips (kImproved only): a pass over the interior
  // edges flips every edge whose two triangles form a convex quadrilateral
  // and whose other diagonal does not raise the largest vertical error over
  // them; then the heap runs again from the flipped vertices. Up to
  // flipPasses passes per round, rounds repeated while one removes at least
  // flipMinGain of the triangles: up to flipCycles rounds at the final bound
  // in error mode, ratioFlipCycles after every stage in ratio mode. 0
  // disables. (Town 512^2 at 0.5 m: 9.3k -> 5.3k triangles; at 0.5 %: RMSE
  // 0.61 -> 0.44 m, max 6.4 -> 3.2 m. With session 11's heap, error mode
  // at 0.5 m, 0 / 1 / 6 rounds: town 3352 / 2257 / 1985 triangles in 0.075
  // / 0.089 / 0.104 s, Montpellier 19.1k / 18.3k / 17.9k in 0.14 / 0.19 /
  // 0.25 s: one round by default.)
  int flipPasses = 1;
  // Ratio mode: flip passes over the bulk stage's (Delaunay) mesh before the
  // first heap stage. Off since session 15: with the exact heap trying every
  // placement (session 11) they no longer pay. From three passes to none, at
  // budgets of 0.2 / 0.5 / 1 / 2 % on the five benchmark inputs: the
  // simplify step 6-46 % faster, the RMSE -11 .. +11 % either way (town 0.5
  // %: 0.108 -> 0.107 m; Bresse filled 0.5 %: 1.015 -> 1.121 m, 1 %: 0.790
  // -> 0.835; Montpellier filled 0.2 %: 2.472 -> 2.271); the 6000 x 6000
  // town at 0.5 % end to end 7.40-7.60 -> 6.60-6.84 s, RMSE 0.160 -> 0.154
  // m. (When they were added, with the heap of then: town 0.5 % RMSE 0.180
  // -> 0.145 m at the same time.)
  int bulkFlipPasses = 0;
  int flipCycles = 1;
  // Ratio mode's rounds: off since session 16. Over greedy insertion's
  // height-step mesh (greedyStepFactor) they no longer pay: at 0.2 / 0.5 /
  // 1 / 2 % on the five benchmark inputs, three rounds against none, the
  // RMSE -27 .. +10 % either way (town 0.2 %: 0.335 with them against 0.243
  // m without; Bresse filled 0.2 %: 1.806 against 1.989; Montpellier 0.5 %:
  // 2.162 against 2.178; Montpellier filled 0.5 %: 2.003 against 1.965 m)
  // for 1.3-3 times the simplify step's time on the real DSMs.
  int ratioFlipCycles = 0;
  double flipMinGain = 0.01;
  // Height refit (kImproved only): after the last collapse, Gauss-Seidel
  // passes over the vertices (which ones: below) move each one vertically
  // towards the height that minimises the squared vertical error of the
  // pixels under its fan (the least-squares heights for the kept
  // triangulation; x, y and the triangles stay, so nothing flips). Each
  // step is clamped so that no pixel of the fan ends further from the
  // surface than growth times the fan's worst error before the step: in
  // error mode growth is 1, so the maxError bound still holds; in ratio
  // mode it is ratioRefitMaxGrowth. 0 passes disable it.
  // Ratio mode, town 512^2 at 0.5 %: RMSE 0.145 -> 0.100 m, max 1.59 ->
  // 1.47 m; Bresse filled 1.306 -> 1.095 m, max 6.26 -> 7.00 m; Montpellier
  // filled 2.228 -> 1.973 m, max 12.8 -> 14.0 m (with a growth of 1: 1.194
  // and 2.098 m). Error mode at 0.5 m, one pass: town RMSE 0.093 -> 0.078,
  // Bresse 0.109 -> 0.099, Montpellier 0.157 -> 0.143 m, about 3 % of the
  // simplify time.
  int ratioRefitPasses = 2;
  double ratioRefitMaxGrowth = 1.1;
  int errorRefitPasses = 1;
  // The refit moves the interior and hole-outline vertices and, with
  // bordersSlide, the other locked vertices off the window border (hole
  // corners; x, y stay, so the footprint and the holes do). Window-border
  // vertices (and, without bordersSlide, every boundary vertex) keep their
  // heights unless refitBorderHeights: a 3D Tiles parent's border is shared
  // with its neighbour; a leaf tile's window border lies in the overlap
  // (cut away; meshWindow keeps at least one pixel of it) or on the
  // raster's edge, so the pipeline sets it. (Ratio 0.5 %, whole inputs
  // with their border refit: Montpellier with holes RMSE 2.476 -> 2.224 m,
  // Bresse with holes 1.540 -> 1.203 m, town 0.100 -> 0.087 m.)
  bool refitBorderHeights = false;
};

struct SimplifyStats {
  int64_t trianglesIn = 0;
  int64_t trianglesOut = 0;
  int64_t planarVertices = 0;     // vertices in planar regions (segmentation)
  int64_t bucketCollapses = 0;    // collapses made by the bucket queue passes
  int64_t heapCollapses = 0;      // collapses made by the exact heap
  int64_t bucketPasses = 0;       // bucket queue drains run (one per error stage)
  int64_t rejectedByError = 0;    // collapses refused by the exact vertical check
  int64_t trianglesAfterPredecimation = 0;  // 0 when the pre-decimation did not run
  int64_t edgeEvaluations = 0;    // exact-heap edge evaluations (cost + flip test of every placement)
  int64_t pixelChecks = 0;        // pixel centres interpolated by the exact vertical checks
  int64_t edgeFlips = 0;          // error-driven edge flips
  int64_t witnessRejects = 0;     // collapses refused by the pixel that refused the vertex's last one, without a scan
  int64_t placementFallbacks = 0; // heap collapses at a placement other than the cheapest (which failed the bound)
  // Thread CPU seconds per phase (diagnostics: not deterministic).
  double predecimateSeconds = 0, setupSeconds = 0, bucketSeconds = 0, heapSeconds = 0, flipSeconds = 0;
};

// Simplifies the grid mesh `gridMesh` (as built by buildGridMesh(grid)) of
// the window `grid`. Guarantees: no triangle of the result flips or becomes
// degenerate seen from above; vertices on the window's border lines
// (x == grid.xs.front()/back(), y == grid.ys.front()/back()) stay on the
// same line(s) (corners stay put; with !bordersSlide every mesh boundary
// vertex stays put); nodata holes stay holes: the covered pixel centres
// (valid and nodata) are exactly those of the grid mesh, and the footprint
// only grows, into holes, by triangles holding no pixel centre but their
// corners (a hole-outline vertex goes only where the outline runs straight
// through it, or, with cutHoleCorners, where it cuts such a triangle off a
// corner bent into the hole); nothing overlaps seen from above. Deterministic:
// the same input gives the same output bytes on any thread. Never throws
// except on allocation failure.
TileMesh simplifyTile(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                      SimplifyStats* stats = nullptr);

// simplifyTile(grid, buildGridMesh(grid), options, stats), the same output
// bytes, without building the grid mesh wherever the bulk stage runs (it
// reads the grid mesh from the grid): about 30 bytes per pixel less memory.
// The mesh is built where the heap must start from it: windows under
// predecimateMinPixels, the plain heap, a bulk stage with fewer triangles
// than the ratio target.
TileMesh simplifyGrid(const HeightGrid& grid, const SimplifyOptions& options, SimplifyStats* stats = nullptr);

}  // namespace landmesh

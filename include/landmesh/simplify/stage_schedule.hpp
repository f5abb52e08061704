// The order of step 3's stages, as pure functions of the options and the
// window: which bulk stage runs, at which bounds the collapse heap runs
// after it, where the edge flips and the height refit come in. The driver
// (simplify_tile.cpp) runs what these return.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/simplify/simplify_tile.hpp"

namespace landmesh {

// Windows of fewer pixels skip the bulk stage: qem then simplifies their
// grid mesh as the paper method does (segmentation, the bucket queue and
// the heap, planar_buckets.hpp), at maxError / 4, / 2 and maxError, then
// flips and refits. At the default tile size only rasters under 128 x 128
// pixels and the edge windows of a raster whose last core is a few pixels
// wide are that small; a --tile-size under 112 (at the default overlap of
// 8) makes every window so. Measured against the bulk stage in such
// windows, the grid path costs 3 to 6 times the CPU time on lidar for
// 4-12 % lower RMSE and 1-2 % fewer triangles, and about 30 times on the
// synthetic town (for 6 % more triangles); it stays because taking the
// bulk stage there changes those runs' tiles, which only a new version
// may do.
inline constexpr int64_t kBulkMinPixels = 128 * 128;
// Ratio mode's bulk stage stops at this vertical error (metres) once it has
// the target's triangles: the first heap stage runs at this bound, the next
// ones at its doublings.
inline constexpr double kRatioBulkBound = 0.8;
// Ratio mode with a budget shared over the raster (budgetBound): the bulk
// stage runs to this share of the tile's bound, so that the heap has
// vertices to choose from at the bound itself.
inline constexpr double kRatioBudgetBulkShare = 0.75;
// Ratio mode without a bulk mesh: the heap's first bound (metres), doubled.
inline constexpr double kRatioFirstBound = 0.05;
// Ratio mode's bounds double up to this (metres); the last stage has none.
inline constexpr double kRatioLastBound = 200;
// Ratio mode where the pixel centres are unevenly spaced (the RTIN bulk
// stage, which takes colour): the largest colour deviation from linear
// interpolation, per RGB channel in [0, 1].
inline constexpr double kRatioBulkColorTolerance = 0.15;
// Greedy insertion's height steps (GreedyInsertionOptions::stepTolerance):
// this many times the bulk stage's bound, and at least kGreedyStepMinimum
// metres: a wall, not a few centimetres of noise.
inline constexpr double kGreedyStepFactor = 4.0;
inline constexpr double kGreedyStepMinimum = 1.0;
// Greedy insertion in ratio mode (kGreedy) goes on until the triangle
// target or this error (metres: rounding; greedy insertion refuses bounds
// under 1e-7).
inline constexpr double kGreedyRatioFloor = 1e-6;

// GreedyInsertionOptions::stepTolerance for a bulk stage to `bound` metres.
double greedyStepTolerance(double bound);

// GreedyInsertionOptions::startBlock of the bulk stage: its insertions
// start from blocks of this many pixels, so that its answer to a local
// change of the heights (an update, see --update) stays near the change
// and fewer of the tile's far seams move.
inline constexpr int kBulkStartBlock = 32;

struct BulkStagePlan {
  bool run = false;
  double bound = 0;           // metres: greedy insertion's (or the RTIN's) vertical bound
  double stepTolerance = 0;   // greedyStepTolerance(bound)
  double colorTolerance = 0;  // the RTIN's, per channel (0: none)
};
// The bulk stage of kImproved (and of kGreedy's fallback): in error mode to
// maxError, in ratio mode to kRatioBulkBound (with a budget bound, to
// kRatioBudgetBulkShare of it) and on until the target.
// None for kPlainHeap and kPaper, which start from the grid mesh.
BulkStagePlan planBulkStage(const SimplifyOptions& options, int width, int height, bool useColor);

// Error mode: a heap run stops collapsing in a region once it stops paying
// there, when fewer than this share of the region's last kHeapStopWindow
// edge evaluations (collapse_heap.hpp) collapsed. Cheapest first, the
// heap's late pops are mostly edges of noisy surfaces (vegetation) that the
// exact check refuses, each refusal costing about what a collapse does:
// there a few more triangles cost far less than trying every edge again
// after each neighbouring collapse. By region, so that a change of the
// heights in one place does not move when the rest of the tile stops.
inline constexpr double kHeapStopShare = 0.05;

struct HeapStage {
  double bound;       // metres (infinity: none, the target alone stops it)
  bool bucketQueue;   // the bucket queue runs first (where segmentation found planar vertices)
  int flipRounds;     // rounds of flips + heap from the flipped vertices after it
  double stopShare;   // the heap run ends below this share of collapses (0: when nothing passes)
};
struct StageSchedule {
  std::vector<HeapStage> stages;
  int flipPassesPerRound = 0;
  // Another flip round only while the last one removed at least this share
  // of the triangles.
  double flipMinGain = 0;
  int refitPasses = 0;
  double refitGrowth = 1;  // see refitHeights
  double refitLimit = 0;   // metres
};
// The heap stages after the bulk stage; bulkBound is the bound of the bulk
// mesh the heap starts from (0: it starts from the grid mesh, or from a
// mesh handed in). Error mode: one stage at maxError over a bulk mesh (its
// triangles already use up to maxError); maxError / 4, / 2 and maxError
// over the grid mesh, so that small errors go first. One flip round at the
// last stage; every heap run stops at kHeapStopShare. Ratio mode: from the
// bulk bound (or kRatioFirstBound) doubling to kRatioLastBound, then
// unbounded, without flips: the stage that reaches the target is not known
// in advance. Ratio mode with a budget bound (SimplifyOptions::budgetBound):
// one stage at it, with a flip round, and the refit as in error mode at
// that bound: the bound holds, and a tile that cannot reach its target
// within it keeps more triangles (the summary line says so past 1.02 F).
// The plain heap: one stage, no flips, no refit.
StageSchedule planHeapStages(const SimplifyOptions& options, double bulkBound);

}  // namespace landmesh

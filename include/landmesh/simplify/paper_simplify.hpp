// --simplify-method paper: step 3 as the seed paper describes it (Liu et
// al., section III.C), on the tile window's grid mesh, without landmesh's
// bulk stage, edge flips or height refit:
// 1. a segmentation of the window into planar regions and complex objects
//    (segmentPlanarRegions, planar_buckets.hpp);
// 2. the planar regions' vertices contracted through the bucket queue with
//    its cheap error, many pairs per bucket (bucketStage);
// 3. the vertex pairs of complex objects through the exact heap: the
//    quadric error with colour, the best contraction position
//    (collapse_heap.hpp).
// It is there to reproduce the paper and to measure what landmesh's
// default (qem) gains over it. Every contraction is checked exactly
// against the pixels, as in every method, so --max-error is a guarantee;
// the window's borders and holes follow tile_topology.hpp's rules, and the
// result has every guarantee of simplifyTile.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/simplify/tile_topology.hpp"

namespace landmesh {

struct PaperStage {
  double bound;      // metres (infinity: none, the target alone stops it)
  bool heapFromAll;  // the heap starts from every pair, not only those of complex objects
};

// The stages of the paper method, each the bucket queue then the heap at
// its bound. Error mode: one stage at maxError (the heap from the complex
// objects' pairs). Ratio mode: from kRatioFirstBound doubling while below
// kRatioLastBound (stage_schedule.hpp), so that small errors go first, then
// one stage without a bound whose heap starts from every pair, so that the
// target is reached wherever the mesh's rules allow it.
std::vector<PaperStage> planPaperStages(const SimplifyOptions& options);

// What the driver (simplify_tile.cpp) has worked out for the window.
struct PaperSetup {
  Vec3 origin;  // the collapse cost's local origin (metres, raster frame)
  bool useColor = false;
  TopologyRules rules;
  int64_t target = 0;  // ratio mode: stop at topology.countedTriangles() <= target; 0 in error mode
};

// Simplifies `gridMesh`, which must be buildGridMesh(grid), by the stages
// of planPaperStages(options). stats (not null): trianglesIn is the
// caller's; planarVertices, the bucket queue's and the heap's counters and
// phase seconds are added.
TileMesh simplifyPaper(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                       const PaperSetup& setup, SimplifyStats* stats);

}  // namespace landmesh

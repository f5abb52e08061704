// The paper's own step 3 for planar regions (Liu et al., section III.C):
// segment the window into planar regions, then contract their vertices many
// pairs per step through a bucket-sorted queue with a cheap error, leaving
// the exact heap (collapse_heap.hpp) the complex objects.
//
// Both run on a grid mesh: --simplify-method paper (paper_simplify.hpp) in
// every window, and qem in the windows it simplifies from their grid mesh
// (under kBulkMinPixels pixels, stage_schedule.hpp). In qem's other windows
// the bulk stage (greedy insertion) has already left planar ground and
// roofs with the few vertices they need.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/simplify/collapse_cost.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/simplify/tile_topology.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {

// A pixel is planar when every second difference of heights through it
// (row, column, both diagonals) is at most this many metres.
inline constexpr double kPlanarTolerance = 0.15;
// 4-connected planar pixels form a planar region from this many pixels on.
inline constexpr int kMinPlanarRegion = 64;

// Per vertex of a mesh of `vertexCount` vertices: 1 where it is a pixel of a
// planar region. All 0 unless the mesh is the grid mesh of `grid` (one
// vertex per valid pixel, row-major: vertexCount equals the valid pixels).
std::vector<uint8_t> segmentPlanarRegions(const HeightGrid& grid, std::size_t vertexCount, int64_t* planarVertices);

// The bucket queue over the planar vertices: candidates (with their
// cheapest removal target by the cheap error: half-edge collapse, the cost
// at the target, no solve) sorted into half-octave buckets of that error;
// the lowest bucket is drained in one step, every pair of it contracted
// (after the exact checks at `bound`) unless its re-evaluated error moved
// it to a higher bucket; the neighbours of a contraction are queued again
// with their new error. Stops when topology.countedTriangles() <= target.
// No exact order inside a bucket (LIFO): a step drains one bucket, as
// many pairs as it holds. stats: bucketCollapses, bucketSteps (buckets
// drained), bucketPasses (one per call), rejectedByError.
void bucketStage(TileTopology& topology, CollapseCost& cost, CollapseCheck& check, const std::vector<uint8_t>& planar,
                 double bound, int64_t target, SimplifyStats* stats);

}  // namespace landmesh

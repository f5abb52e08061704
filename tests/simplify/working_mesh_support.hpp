// The simplifier's units set up on one window as simplify_tile.cpp sets
// them up, for the tests of each unit (heap, flips, refit) on a real
// working mesh.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/collapse_cost.hpp"
#include "landmesh/simplify/collapse_heap.hpp"
#include "landmesh/simplify/edge_flips.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "landmesh/simplify/tile_topology.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh::test {

// Greedy insertion's mesh of g to `bound` metres, as the bulk stage builds it.
inline TileMesh bulkMesh(const HeightGrid& g, double bound) {
  GreedyInsertionOptions gio;
  gio.bound = bound;
  gio.stepTolerance = greedyStepTolerance(bound);
  gio.startBlock = kBulkStartBlock;
  TileMesh out;
  EXPECT_TRUE(greedyInsertionFromGrid(g, &out, gio));
  return out;
}

struct WorkingMesh {
  // `mesh` over `grid` (which must outlive this), colour off; rules and
  // minimum height as simplifyTile's defaults, and its cost origin: the
  // window's south-west corner at the height of the grid mesh's first
  // triangle's first vertex.
  WorkingMesh(const HeightGrid& grid, TileMesh mesh, TopologyRules rules = {})
      : frame(GridFrame::of(grid)),
        minHeight(1e-4 * std::min(frame.dx, frame.dy)),
        cost(mesh, {grid.xs.front(), grid.ys.back(), firstHeight(grid)}, false, 1.0),
        topology(grid, std::move(mesh), withDefaults(rules)),
        check(grid),
        collapseCheck(topology, check, minHeight),
        heap(topology, cost, collapseCheck, SimplifyOptions{}.cutLines, frame, &stats),
        flips(topology, check, minHeight) {}

  static double firstHeight(const HeightGrid& grid) {
    const TileMesh m = buildGridMesh(grid);
    return m.positions[m.triangles[0].v[0]].z;
  }
  static TopologyRules withDefaults(TopologyRules r) {
    if (r.cutHoleCornersInside == Rect{}) r.cutHoleCornersInside = SimplifyOptions{}.cutHoleCornersInside;
    return r;
  }
  TileMesh result() const {
    std::vector<uint32_t> old;
    return topology.compact(&old);
  }
  // One flip round as the driver runs it: a pass, then the heap from the
  // flipped vertices. Returns the flips.
  int64_t flipRound(double bound, bool liveWithinBound, double stopShare = 0) {
    flips.clearFlipped();
    const int64_t f = flips.pass();
    if (f > 0) heap.run(bound, 0, liveWithinBound, &flips.flippedVertices(), stopShare);
    return f;
  }

  GridFrame frame;
  double minHeight;
  SimplifyStats stats;
  CollapseCost cost;
  TileTopology topology;
  VerticalCheck check;
  CollapseCheck collapseCheck;
  CollapseHeap heap;
  EdgeFlips flips;
};

}  // namespace landmesh::test

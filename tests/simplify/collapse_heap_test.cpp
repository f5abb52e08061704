#include "landmesh/simplify/collapse_heap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"
#include "simplify/working_mesh_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::windowRect;

// The heap alone from the grid mesh keeps every guarantee and the bound,
// one vertex per collapse. It stops when no queued edge passes: edges whose
// fans changed around another collapse are keyed again only around the
// kept vertex, so a second run at the same bound finds a few more.
TEST(CollapseHeap, FromTheGridMeshKeepsTheBound) {
  for (bool holes : {false, true}) {
    SCOPED_TRACE(holes ? "holes" : "no holes");
    const HeightGrid g = test::scene(2, 90, 80, holes);
    const TileMesh grid = buildGridMesh(g);
    test::WorkingMesh w(g, grid);
    w.heap.run(0.3, 0, false);
    const TileMesh out = w.result();
    expectTileInvariants(grid, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.3);
    EXPECT_LT(out.triangles.size(), grid.triangles.size() / 10);
    EXPECT_EQ(w.stats.heapCollapses, int64_t(grid.positions.size() - out.positions.size()));
    const int64_t collapses = w.stats.heapCollapses;
    w.heap.run(0.3, 0, false);
    EXPECT_LE(w.stats.heapCollapses, collapses + collapses / 100);
    EXPECT_GT(w.stats.rejectedByError, 0);
  }
}

// With a stop share the run ends once it stops paying: on a rough surface
// (most late edges refused) far fewer evaluations for a few more
// triangles, the bound kept.
// A gentle slope, every other 40 x 40 pixel square of it under trees (3 m
// of noise), at 0.5 m per pixel.
HeightGrid treeSquares(uint32_t seed, int side) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  return test::makeGrid(side, side, 0.5, [&](int i, int j) {
    const double trees = (i / 40 + j / 40) % 2 ? 3 * u(rng) : 0.05 * u(rng);
    return float(10 + 0.02 * i + trees);
  });
}

TEST(CollapseHeap, StopShareEndsTheRunWhenCollapsesGetRare) {
  const HeightGrid g = treeSquares(9, 200);
  const TileMesh grid = buildGridMesh(g);
  test::WorkingMesh full(g, test::bulkMesh(g, 0.3)), stopped(g, test::bulkMesh(g, 0.3));
  full.heap.run(0.3, 0, true);
  stopped.heap.run(0.3, 0, true, nullptr, 0.05);
  EXPECT_LT(stopped.stats.edgeEvaluations, full.stats.edgeEvaluations * 3 / 4);
  EXPECT_GT(stopped.stats.heapCollapses, full.stats.heapCollapses * 9 / 10);
  const TileMesh out = stopped.result();
  expectTileInvariants(grid, out, g);
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.3);
}

// The stop share is measured region by region (kHeapStopRegion), so a
// change of the heights in one corner leaves what the run keeps far from
// it as it was: with one share over the whole window, the change moved the
// moment every region stopped.
TEST(CollapseHeap, StopShareIsMeasuredByRegion) {
  const HeightGrid before = treeSquares(4, 256);
  HeightGrid after = before;
  for (int j = 10; j < 40; ++j)
    for (int i = 10; i < 40; ++i) after.z[after.index(i, j)] += 2.0f;
  auto farVertices = [](const HeightGrid& g) {
    test::WorkingMesh w(g, test::bulkMesh(g, 0.3));
    w.heap.run(0.3, 0, true, nullptr, 0.05);
    std::vector<Vec3> far;
    for (const Vec3& p : w.result().positions)
      if (p.x > g.xs[3 * kHeapStopRegion] && p.y < g.ys[3 * kHeapStopRegion]) far.push_back(p);
    return far;
  };
  const std::vector<Vec3> a = farVertices(before), b = farVertices(after);
  ASSERT_GT(a.size(), 200u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k] == b[k]) << k;
}

// With a target and no bound the heap stops at the target's count.
TEST(CollapseHeap, StopsAtTheTarget) {
  const HeightGrid g = test::scene(3, 80, 70, false);
  const TileMesh grid = buildGridMesh(g);
  test::WorkingMesh w(g, grid);
  const int64_t target = 200;
  w.heap.run(std::numeric_limits<double>::infinity(), target, false);
  EXPECT_LE(w.topology.countedTriangles(), target);
  EXPECT_GE(w.topology.countedTriangles(), target - 2);
  expectTileInvariants(grid, w.result(), g);
}

// Off-lattice placements beside a cut line land on it; on the lattice
// (the endpoints) they stay where they are.
TEST(CollapseHeap, PlacementsBesideACutLineSnapOntoIt) {
  const HeightGrid g = test::townWindow(256, 0.0);
  const GridFrame f = GridFrame::of(g);
  const TileMesh grid = buildGridMesh(g);
  const double line = f.x0 + 100.5 * f.dx;  // a vertical pixel edge
  SimplifyStats stats;
  test::WorkingMesh w(g, test::bulkMesh(g, 0.5));
  CollapseHeap heap(w.topology, w.cost, w.collapseCheck,
                    Rect{line, -SimplifyOptions::kUnbounded, SimplifyOptions::kUnbounded, SimplifyOptions::kUnbounded},
                    f, &stats);
  heap.run(0.5, 0, true);
  const TileMesh out = w.result();
  expectTileInvariants(grid, out, g);
  int beside = 0;
  for (const Vec3& p : out.positions) beside += p.x != line && std::fabs(p.x - line) < kCutLineSnapPixels * f.dx;
  EXPECT_EQ(beside, 0);
}

}  // namespace
}  // namespace landmesh

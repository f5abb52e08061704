// The error-driven edge flips (edge_flips.hpp).
#include "landmesh/simplify/edge_flips.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <utility>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "simplify/simplify_test_support.hpp"
#include "simplify/working_mesh_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::townWindow;
using test::windowRect;

std::set<std::pair<double, double>> footprintVertices(const TileMesh& m) {
  std::set<std::pair<double, double>> s;
  for (const Tri& t : m.triangles)
    for (uint32_t v : t.v) s.insert({m.positions[v].x, m.positions[v].y});
  return s;
}

// A pass keeps the vertices, the triangle count and every guarantee, and
// never raises the largest error (no flip raises its quadrilateral's), on
// a town window's bulk mesh with and without holes.
TEST(EdgeFlips, KeepTheVerticesAndNeverRaiseTheError) {
  for (double holes : {0.0, 0.01}) {
    SCOPED_TRACE("holes " + std::to_string(holes));
    const HeightGrid g = townWindow(256, holes);
    const TileMesh grid = buildGridMesh(g);
    test::WorkingMesh w(g, test::bulkMesh(g, 0.5));
    const TileMesh before = w.result();
    const VerticalError eb = measureVerticalError(before, g, windowRect(g));
    const int64_t flips = w.flips.pass();
    EXPECT_GT(flips, 0);
    const TileMesh after = w.result();
    expectTileInvariants(grid, after, g);
    EXPECT_EQ(after.triangles.size(), before.triangles.size());
    EXPECT_TRUE(footprintVertices(after) == footprintVertices(before));
    EXPECT_FALSE(after.triangles == before.triangles);
    const VerticalError ea = measureVerticalError(after, g, windowRect(g));
    EXPECT_LE(ea.max, eb.max);
    EXPECT_LE(ea.max, 0.5);
    // A second pass only visits what the first one changed, and ends.
    for (int k = 0; k < 20 && w.flips.pass() > 0; ++k) {
    }
    EXPECT_LE(measureVerticalError(w.result(), g, windowRect(g)).max, eb.max);
  }
}

// The round the driver runs at the last error stage: after the heap, flips
// let the heap remove more triangles at the same bound (the fans a
// half-edge collapse leaves behind become triangulations on which more
// collapses pass), and simplifyTile is exactly this composition (the
// refit then moves heights only).
TEST(EdgeFlips, RoundAfterTheHeapRemovesMoreAtTheSameBound) {
  for (double holes : {0.0, 0.01}) {
    SCOPED_TRACE("holes " + std::to_string(holes));
    const HeightGrid g = townWindow(256, holes);
    const TileMesh grid = buildGridMesh(g);
    test::WorkingMesh w(g, test::bulkMesh(g, 0.5));
    w.heap.run(0.5, 0, true, nullptr, kHeapStopShare);
    const int64_t heapOnly = w.topology.aliveTriangles();
    EXPECT_GT(w.flipRound(0.5, true, kHeapStopShare), 0);
    const TileMesh out = w.result();
    expectTileInvariants(grid, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
    EXPECT_LT(double(out.triangles.size()), 0.99 * double(heapOnly)) << heapOnly << " after the heap alone";
    SimplifyOptions o;
    o.maxError = 0.5;
    EXPECT_TRUE(simplifyTile(g, grid, o).triangles == out.triangles);
  }
}

}  // namespace
}  // namespace landmesh

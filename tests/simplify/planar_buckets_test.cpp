#include "landmesh/simplify/planar_buckets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"
#include "simplify/working_mesh_support.hpp"

namespace landmesh {
namespace {

using test::makeGrid;

// A tilted plane with a rough patch: the plane's pixels are planar, the
// patch's are not; a mesh that is not the grid mesh has no planar vertex.
TEST(PlanarBuckets, SegmentationFindsThePlanarRegion) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const HeightGrid g = makeGrid(40, 30, 0.5, [&](int i, int j) {
    const double z = 0.2 * i - 0.1 * j;
    return float(i >= 10 && i < 20 && j >= 10 && j < 20 ? z + u(rng) : z);
  });
  int64_t planar = 0;
  const std::vector<uint8_t> p = segmentPlanarRegions(g, g.z.size(), &planar);
  EXPECT_EQ(p[g.index(2, 2)], 1);
  EXPECT_EQ(p[g.index(35, 25)], 1);
  EXPECT_EQ(p[g.index(15, 15)], 0);
  EXPECT_GT(planar, 40 * 30 - 14 * 14);
  EXPECT_LT(planar, 40 * 30 - 10 * 10);
  int64_t none = 0;
  const std::vector<uint8_t> q = segmentPlanarRegions(g, 10, &none);
  EXPECT_EQ(none, 0);
  EXPECT_EQ(q, std::vector<uint8_t>(10, 0));
}

// The queue contracts the planar regions of a small window within the
// bound, keeping every guarantee; the rough patch is left to the heap.
TEST(PlanarBuckets, QueueContractsThePlanarRegionsWithinTheBound) {
  const HeightGrid g = test::scene(1, 60, 50, false);
  const TileMesh grid = buildGridMesh(g);
  test::WorkingMesh w(g, grid);
  const std::vector<uint8_t> planar = segmentPlanarRegions(g, grid.positions.size(), &w.stats.planarVertices);
  ASSERT_GT(w.stats.planarVertices, 0);
  bucketStage(w.topology, w.cost, w.collapseCheck, planar, 0.2, 0, &w.stats);
  const TileMesh out = w.result();
  test::expectTileInvariants(grid, out, g);
  EXPECT_LE(measureVerticalError(out, g, test::windowRect(g)).max, 0.2);
  EXPECT_GT(w.stats.bucketCollapses, w.stats.planarVertices / 2);
  EXPECT_EQ(w.stats.bucketPasses, 1);
  EXPECT_EQ(w.stats.heapCollapses, 0);
}

// One run of the queue takes a whole tilted plane (every pixel planar,
// the border vertices sliding along their lines) down to a few triangles,
// contracting many pairs per bucket.
TEST(PlanarBuckets, QueueTakesAPlaneDownToAFewTrianglesInOnePass) {
  const HeightGrid g = makeGrid(200, 150, 0.5, [](int i, int j) { return float(30 + 0.05 * i + 0.02 * j); });
  const TileMesh grid = buildGridMesh(g);
  test::WorkingMesh w(g, grid);
  const std::vector<uint8_t> planar = segmentPlanarRegions(g, grid.positions.size(), &w.stats.planarVertices);
  EXPECT_EQ(w.stats.planarVertices, 200 * 150);
  bucketStage(w.topology, w.cost, w.collapseCheck, planar, 0.01, 0, &w.stats);
  const TileMesh out = w.result();
  test::expectTileInvariants(grid, out, g);
  EXPECT_LE(measureVerticalError(out, g, test::windowRect(g)).max, 0.01);
  EXPECT_LE(out.triangles.size(), 8u);
  EXPECT_EQ(w.stats.bucketPasses, 1);
  EXPECT_GE(w.stats.bucketCollapses, 200 * 150 - 8);
  EXPECT_LT(20 * w.stats.bucketSteps, w.stats.bucketCollapses);
  EXPECT_EQ(w.stats.heapCollapses, 0);
}

// The queue stops at the ratio target, and refuses what the bound refuses:
// a gently curved roof (planar to the segmentation, 7 m high) keeps the
// vertices a bound of 5 cm needs.
TEST(PlanarBuckets, QueueStopsAtTheTargetAndKeepsTheBound) {
  const HeightGrid g = makeGrid(120, 100, 0.5, [](int i, int) { return float(0.002 * (i - 60) * (i - 60)); });
  const TileMesh grid = buildGridMesh(g);
  {
    test::WorkingMesh w(g, grid);
    const std::vector<uint8_t> planar = segmentPlanarRegions(g, grid.positions.size(), &w.stats.planarVertices);
    bucketStage(w.topology, w.cost, w.collapseCheck, planar, 0.05, 5000, &w.stats);
    EXPECT_LE(w.topology.countedTriangles(), 5000);
    EXPECT_GE(w.topology.countedTriangles(), 4990);
  }
  test::WorkingMesh w(g, grid);
  const std::vector<uint8_t> planar = segmentPlanarRegions(g, grid.positions.size(), &w.stats.planarVertices);
  EXPECT_EQ(w.stats.planarVertices, 120 * 100);
  bucketStage(w.topology, w.cost, w.collapseCheck, planar, 0.05, 0, &w.stats);
  const TileMesh out = w.result();
  test::expectTileInvariants(grid, out, g);
  EXPECT_LE(measureVerticalError(out, g, test::windowRect(g)).max, 0.05);
  EXPECT_GT(w.stats.rejectedByError, 0);
  EXPECT_LT(out.triangles.size(), grid.triangles.size() / 20);
}

}  // namespace
}  // namespace landmesh

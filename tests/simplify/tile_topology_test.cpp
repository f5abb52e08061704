#include "landmesh/simplify/tile_topology.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using enum VertexKind;
using test::makeGrid;

TopologyRules everywhere() {
  TopologyRules r;
  r.cutHoleCornersInside = {-1e9, -1e9, 1e9, 1e9};
  return r;
}

// A 5 x 4 grid mesh: vertex (i, j) is j * 5 + i.
HeightGrid small() { return makeGrid(5, 4, 1.0, [](int i, int j) { return float(i + 2 * j); }); }

TEST(TileTopology, ClassifiesCornersBordersAndInterior) {
  const HeightGrid g = small();
  TileTopology t(g, buildGridMesh(g), everywhere());
  for (uint32_t corner : {0u, 4u, 15u, 19u}) EXPECT_EQ(t.kind(corner), kLocked) << corner;
  for (uint32_t v : {1u, 2u, 3u, 16u, 17u, 18u}) EXPECT_EQ(t.kind(v), kBorderY) << v;
  for (uint32_t v : {5u, 10u, 9u, 14u}) EXPECT_EQ(t.kind(v), kBorderX) << v;
  for (uint32_t v : {6u, 7u, 8u, 11u, 12u, 13u}) EXPECT_EQ(t.kind(v), kFree) << v;
  TopologyRules locked = everywhere();
  locked.bordersSlide = false;
  TileTopology l(g, buildGridMesh(g), locked);
  for (uint32_t v : {1u, 5u, 9u, 18u}) EXPECT_EQ(l.kind(v), kLocked) << v;
  EXPECT_EQ(l.kind(6), kFree);
  EXPECT_EQ(t.aliveTriangles(), 24);
  EXPECT_EQ(t.countedTriangles(), 24);
  for (uint32_t v = 0; v < 20; ++v) EXPECT_EQ(t.ownPixel(v), v);
}

TEST(TileTopology, HoleOutlinesAreHoleLines) {
  // A 7 x 7 grid with one nodata pixel in the middle: the grid mesh's hole
  // is the diamond through its four axis neighbours (the cells with three
  // valid corners keep the triangle away from it).
  const HeightGrid g = makeGrid(7, 7, 1.0, [](int i, int j) { return i == 3 && j == 3 ? NAN : 1.0f; });
  const TileMesh m = buildGridMesh(g);
  TileTopology t(g, m, everywhere());
  std::vector<uint32_t> outline;
  for (uint32_t v = 0; v < t.vertexCount(); ++v)
    if (t.kind(v) == kHoleLine) outline.push_back(t.ownPixel(v));
  std::sort(outline.begin(), outline.end());
  EXPECT_EQ(outline, (std::vector<uint32_t>{3 * 7 - 4, 3 * 7 + 2, 3 * 7 + 4, 4 * 7 + 3}));
  // The diamond turns at every vertex: cutting a corner off is allowed
  // where the triangle it cuts holds no pixel centre, which here it does
  // (the nodata one).
  for (uint32_t v = 0; v < t.vertexCount(); ++v) {
    if (t.kind(v) != kHoleLine) continue;
    std::vector<uint32_t> ring;
    t.ringOf(v, ring);
    for (uint32_t k : ring) EXPECT_FALSE(t.mayRemoveOnto(v, k, t.sharedTriangles(v, k)));
  }
}

TEST(TileTopology, BorderVerticesOnlyGoAlongTheirLine) {
  const HeightGrid g = small();
  TileTopology t(g, buildGridMesh(g), everywhere());
  // 2 (north border) onto 1 or 3 along it, not onto 7 inside.
  EXPECT_TRUE(t.mayRemoveOnto(2, 1, t.sharedTriangles(2, 1)));
  EXPECT_TRUE(t.mayRemoveOnto(2, 3, t.sharedTriangles(2, 3)));
  EXPECT_FALSE(t.mayRemoveOnto(2, 7, t.sharedTriangles(2, 7)));
  // Corners never go; interior vertices anywhere.
  EXPECT_FALSE(t.mayRemoveOnto(0, 1, t.sharedTriangles(0, 1)));
  EXPECT_TRUE(t.mayRemoveOnto(7, 2, t.sharedTriangles(7, 2)));
  EXPECT_EQ(t.sharedTriangles(0, 19), 0);
}

TEST(TileTopology, CollapseRemovesTheEdgesTrianglesAndKeepsTheRest) {
  const HeightGrid g = small();
  TileTopology t(g, buildGridMesh(g), everywhere());
  std::vector<uint32_t> ring;
  t.ringOf(7, ring);
  EXPECT_EQ(ring.size(), 6u);
  ASSERT_TRUE(t.linkConditionHolds(7, 8));
  const uint32_t v7 = t.version(7), v8 = t.version(8);
  // The plan's new triangles: 8's fan without the two on the edge, moved.
  CollapsePlan p{7, 8, t.position(8), 0};
  int newTriangles = 0;
  t.forEachNewTriangle(p, false, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    EXPECT_GT(orient2d(a, b, c), 0);
    ++newTriangles;
    return true;
  });
  EXPECT_EQ(newTriangles, 4);  // 7's six triangles but the two on (7, 8)
  std::vector<uint32_t> changed;
  t.collapse(p, &changed);
  EXPECT_EQ(t.kind(7), kDead);
  EXPECT_TRUE(t.trianglesOf(7).empty());
  EXPECT_EQ(t.aliveTriangles(), 22);
  EXPECT_GT(t.version(7), v7);
  EXPECT_GT(t.version(8), v8);
  for (uint32_t tr : changed) EXPECT_TRUE(t.alive(tr));
  for (uint32_t tr : t.trianglesOf(8)) EXPECT_TRUE(t.alive(tr));
  std::vector<uint32_t> old;
  const TileMesh out = t.compact(&old);
  EXPECT_EQ(out.positions.size(), 19u);
  EXPECT_EQ(out.triangles.size(), 22u);
  EXPECT_EQ(std::count(old.begin(), old.end(), 7u), 0);
  for (const Tri& tr : out.triangles)
    EXPECT_GT(orient2d(out.positions[tr.v[0]], out.positions[tr.v[1]], out.positions[tr.v[2]]), 0);
}

TEST(TileTopology, LinkConditionRefusesAFold) {
  // A triangle a, b, w split at c: a and b share the neighbour w, which is
  // no apex of the edge's one triangle (a, b, c); contracting (a, b) would
  // make (b, w, c) and (w, a, c) one doubled triangle.
  const HeightGrid g = makeGrid(3, 3, 1.0, [](int, int) { return 0.0f; });
  TileMesh m;
  m.positions = {{0.5, 0.5, 0}, {2.5, 0.5, 0}, {1.5, 2.5, 0}, {1.5, 1.5, 0}};  // a, b, w, c
  m.triangles = {{{0, 1, 3}}, {{1, 2, 3}}, {{2, 0, 3}}};
  TileTopology t(g, m, everywhere());
  EXPECT_EQ(t.sharedTriangles(0, 1), 1);
  EXPECT_FALSE(t.linkConditionHolds(0, 1));
  EXPECT_TRUE(t.linkConditionHolds(0, 3));  // c's edges: the apices are exactly the common neighbours
  EXPECT_EQ(t.kind(3), kFree);
}

TEST(TileTopology, RegionCountWeighsCrossingTriangles) {
  const HeightGrid g = small();
  TopologyRules r = everywhere();
  r.countInRegion = true;
  r.region = {1.0, 1.0, 3.0, 3.0};  // x in [1, 3], y in [1, 3]: pixel centres 0.5 .. 4.5
  TileTopology t(g, buildGridMesh(g), r);
  // Weights: 1 inside the closed rectangle, 0 outside, kCrossingTriangleWeight across.
  const TileMesh m = buildGridMesh(g);
  int64_t expected = 0;
  for (const Tri& tr : m.triangles) {
    int in = 0, out = 0;
    for (uint32_t v : tr.v) {
      const Vec3& p = m.positions[v];
      if (p.x > 1 && p.x < 3 && p.y > 1 && p.y < 3) ++in;
      else if (p.x < 1 || p.x > 3 || p.y < 1 || p.y > 3) ++out;
    }
    expected += out == 0 ? 1 : in == 0 ? 0 : kCrossingTriangleWeight;
  }
  EXPECT_EQ(t.countedTriangles(), expected);
  EXPECT_GT(expected, 0);
  EXPECT_NE(expected, t.aliveTriangles());
}

TEST(TileTopology, FlipReplacesTheDiagonal) {
  const HeightGrid g = small();
  const TileMesh m = buildGridMesh(g);
  TileTopology t(g, m, everywhere());
  // An interior edge: find triangle t1 with an edge (a, b) of free vertices.
  for (uint32_t t1 = 0; t1 < t.triangleCount(); ++t1) {
    const Tri tr = t.triangle(t1);
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = tr.v[e], b = tr.v[(e + 1) % 3], c = tr.v[(e + 2) % 3];
      uint32_t t2, d;
      if (t.kind(a) != kFree || t.kind(b) != kFree || !t.acrossEdge(t1, a, b, &t2, &d)) continue;
      const Vec3 &pa = t.position(a), &pb = t.position(b), &pc = t.position(c), &pd = t.position(d);
      if (!(orient2d(pa, pd, pc) > 0 && orient2d(pd, pb, pc) > 0) || t.hasEdge(c, d)) continue;
      const uint32_t s1 = t.stamp(t1), s2 = t.stamp(t2);
      t.flip(t1, t2, a, b, c, d);
      EXPECT_TRUE(t.hasEdge(c, d));
      EXPECT_FALSE(t.hasEdge(a, b));
      EXPECT_GT(t.stamp(t1), s1);
      EXPECT_GT(t.stamp(t2), s2);
      EXPECT_EQ(t.aliveTriangles(), 24);
      return;
    }
  }
  FAIL() << "no flippable edge";
}

}  // namespace
}  // namespace landmesh

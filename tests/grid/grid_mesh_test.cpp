#include "landmesh/grid/grid_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace landmesh {
namespace {

HeightGrid makeGrid(int w, int h, std::vector<float> z) {
  HeightGrid g;
  g.width = w;
  g.height = h;
  g.z = std::move(z);
  for (int i = 0; i < w; ++i) g.xs.push_back(0.5 + i);
  for (int j = 0; j < h; ++j) g.ys.push_back(h - 0.5 - j);
  return g;
}

void expectAllCounterClockwise(const TileMesh& m) {
  for (const Tri& t : m.triangles) {
    EXPECT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0.0);
  }
}

TEST(GridMesh, TwoTrianglesPerCellCounterClockwise) {
  HeightGrid g = makeGrid(4, 3, std::vector<float>(12, 5.0f));
  TileMesh m = buildGridMesh(g);
  EXPECT_EQ(m.positions.size(), 12u);
  EXPECT_EQ(m.triangles.size(), 2u * 3u * 2u);
  expectAllCounterClockwise(m);
  EXPECT_EQ(m.positions[0], (Vec3{0.5, 2.5, 5.0}));
}

TEST(GridMesh, SplitsAlongShorterDiagonal) {
  // NW=0 NE=10 / SW=10 SE=0: NW-SE diagonal is flat, so it must be used.
  TileMesh m = buildGridMesh(makeGrid(2, 2, {0, 10, 10, 0}));
  ASSERT_EQ(m.triangles.size(), 2u);
  for (const Tri& t : m.triangles) {
    bool hasA = false, hasD = false;
    for (uint32_t v : t.v) hasA |= v == 0, hasD |= v == 3;
    EXPECT_TRUE(hasA && hasD);
  }
  // The other way round: NE-SW is flat.
  TileMesh m2 = buildGridMesh(makeGrid(2, 2, {10, 0, 0, 20}));
  for (const Tri& t : m2.triangles) {
    bool hasB = false, hasC = false;
    for (uint32_t v : t.v) hasB |= v == 1, hasC |= v == 2;
    EXPECT_TRUE(hasB && hasC);
  }
  expectAllCounterClockwise(m);
  expectAllCounterClockwise(m2);
}

TEST(GridMesh, NoTriangleTouchesInvalidHeight) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // 3x3 with the centre invalid: no cell has four valid corners, each has three.
  HeightGrid g = makeGrid(3, 3, {1, 1, 1, 1, nan, 1, 1, 1, 1});
  TileMesh m = buildGridMesh(g);
  EXPECT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 4u);
  expectAllCounterClockwise(m);
  // Two invalid corners in a cell: nothing.
  TileMesh m2 = buildGridMesh(makeGrid(2, 2, {1, nan, nan, 1}));
  EXPECT_TRUE(m2.triangles.empty());
}

TEST(GridMesh, CopiesColours) {
  HeightGrid g = makeGrid(2, 2, {1, 2, 3, 4});
  g.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  TileMesh m = buildGridMesh(g);
  ASSERT_TRUE(m.hasColors());
  EXPECT_EQ(m.colors[2], (Rgb{0, 0, 1}));
}

TEST(GridMesh, DegenerateGridsGiveNoTriangles) {
  EXPECT_TRUE(buildGridMesh(makeGrid(1, 5, std::vector<float>(5, 1.0f))).triangles.empty());
  EXPECT_TRUE(buildGridMesh(makeGrid(5, 1, std::vector<float>(5, 1.0f))).triangles.empty());
}

}  // namespace
}  // namespace landmesh


namespace landmesh {
namespace {

// gridTriangleCount and gridTrianglesInCore against the mesh itself, on
// random grids with nodata of every density (cells of 2, 3 and 4 valid
// corners, nodata in the first cells).
TEST(GridMesh, TriangleCountsAgreeWithTheMesh) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 2 + trial % 9, h = 2 + (trial * 5) % 11;
    const float holes = 0.1f * float(trial % 8);
    std::vector<float> z(std::size_t(w) * h);
    for (float& v : z) v = u(rng) < holes ? std::numeric_limits<float>::quiet_NaN() : 10 * u(rng);
    const HeightGrid g = makeGrid(w, h, z);
    const TileMesh m = buildGridMesh(g);
    SCOPED_TRACE("trial " + std::to_string(trial));
    std::size_t first = std::size_t(-1);
    EXPECT_EQ(gridTriangleCount(g, &first), int64_t(m.triangles.size()));
    if (!m.triangles.empty()) EXPECT_EQ(double(g.z[first]), m.positions[m.triangles[0].v[0]].z);
    else EXPECT_EQ(first, std::size_t(-1));
    // Cores on pixel edges, through cells, on pixel centres, beyond the grid.
    for (const Rect& core : {Rect{1.0, 1.0, w - 1.0, h - 1.5}, Rect{1.2, 0.7, w - 1.9, h - 0.8},
                             Rect{0.5, 0.5, w - 1.5, h - 0.5}, Rect{-5.0, -5.0, w + 5.0, h + 5.0}}) {
      int64_t inCore = 0;
      for (const Tri& t : m.triangles) {
        const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
        inCore += inCoreHalfOpen(core, (a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0);
      }
      EXPECT_EQ(gridTrianglesInCore(g, core), inCore) << core.xmin << " " << core.ymin;
    }
  }
}

}  // namespace
}  // namespace landmesh

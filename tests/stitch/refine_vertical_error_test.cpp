#include "landmesh/stitch/refine_vertical_error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/simplify/simplify_tile.hpp"

namespace landmesh {
namespace {

HeightGrid bumpyGrid(int w, int h, unsigned seed) {
  HeightGrid g;
  g.width = w;
  g.height = h;
  for (int i = 0; i < w; ++i) g.xs.push_back(0.5 + i);
  for (int j = 0; j < h; ++j) g.ys.push_back(h - 0.5 - j);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-0.05f, 0.05f);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const bool roof = i > w / 3 && i < 2 * w / 3 && j > h / 4 && j < h / 2;
      g.z.push_back((roof ? 6.0f : 0.0f) + 0.1f * i + noise(rng));
    }
  return g;
}

// 10 x 10 pixels of 1 m, flat at 0 but for one spike of height z at
// (col, row).
HeightGrid spikeGrid(int col, int row, float z) {
  HeightGrid g;
  g.width = g.height = 10;
  for (int i = 0; i < g.width; ++i) g.xs.push_back(i + 0.5);
  for (int j = 0; j < g.height; ++j) g.ys.push_back(g.height - j - 0.5);
  g.z.assign(100, 0.0f);
  g.z[g.index(col, row)] = z;
  return g;
}

// Two triangles over the whole grid: far from the bumpy surface.
TileMesh coarseMesh(const HeightGrid& g) {
  TileMesh m;
  const double x0 = g.xs.front(), x1 = g.xs.back(), y0 = g.ys.back(), y1 = g.ys.front();
  m.positions = {{x0, y0, 0}, {x1, y0, 0.1 * (g.width - 1)}, {x1, y1, 0.1 * (g.width - 1)}, {x0, y1, 0}};
  m.triangles = {{{0, 1, 2}}, {{0, 2, 3}}};
  return m;
}

// A T-junction (a mesh the caller may hand over, such as a 3D Tiles
// parent's welded children): vertex q of two triangles lies on the long edge
// of a third. The pixel at q is off that third triangle by 5 m; refining it
// must not put a second vertex at q's place (a later split there made a
// degenerate triangle: fuzzer finding refine_point_on_another_triangles_vertex).
TEST(RefineToMaxError, NeverPutsASecondVertexWhereOneIs) {
  HeightGrid g;
  g.width = 3;
  g.height = 3;
  g.xs = {0.5, 1.5, 2.5};
  g.ys = {2.5, 1.5, 0.5};
  g.z.assign(9, 0.0f);
  g.z[g.index(1, 1)] = 5.0f;
  TileMesh m;
  // 0 (0.5, 0.5), 1 (2.5, 0.5), 2 (0.5, 2.5): the big triangle, its edge
  // 1 -> 2 through q = 4 (1.5, 1.5); 3 (2.5, 2.5) with q on the other side.
  m.positions = {{0.5, 0.5, 0}, {2.5, 0.5, 0}, {0.5, 2.5, 0}, {2.5, 2.5, 0}, {1.5, 1.5, 5}};
  m.triangles = {{{0, 1, 2}}, {{1, 3, 4}}, {{4, 3, 2}}};
  refineToMaxError(m, g, Rect{0, 0, 3, 3}, 0.1);
  std::vector<std::pair<double, double>> xy;
  for (const Vec3& p : m.positions) xy.push_back({p.x, p.y});
  std::sort(xy.begin(), xy.end());
  EXPECT_TRUE(std::adjacent_find(xy.begin(), xy.end()) == xy.end()) << "two vertices at one place";
  for (const Tri& t : m.triangles)
    EXPECT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0);
}

TEST(RefineToMaxError, RestoresTheBoundKeepingBorderVerticesAndOrientation) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    HeightGrid g = bumpyGrid(40, 30, seed);
    TileMesh m = coarseMesh(g);
    const std::vector<Vec3> before = m.positions;
    const Rect region{0, 0, 40, 30};
    EXPECT_GT(measureVerticalError(m, g, region).max, 1.0);
    RefineStats stats = refineToMaxError(m, g, region, 0.2);
    EXPECT_GT(stats.inserted, 0);
    VerticalError after = measureVerticalError(m, g, region);
    EXPECT_LE(after.max, 0.2 + 1e-9);
    EXPECT_EQ(after.samples, 40 * 30);
    for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(m.positions[i], before[i]);
    double area = 0;
    for (const Tri& t : m.triangles) {
      const double a = orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]);
      EXPECT_GT(a, 0.0);
      area += a;
    }
    EXPECT_NEAR(area, 2.0 * 39 * 29, 1e-6);  // same footprint: nothing added outside
  }
}

// onlyAtRegionLines: a mesh of four triangles around a centre vertex, the
// left pair with corners on the region's west line (x = 0.5), the right
// pair without: only the left pair is refined.
TEST(RefineToMaxError, OnlyAtRegionLinesRefinesTheTrianglesAtTheLines) {
  HeightGrid g = bumpyGrid(40, 30, 2);
  for (float& z : g.z) z = 0.0f;
  g.z[g.index(5, 15)] = 3.0f;   // under the left pair
  g.z[g.index(34, 15)] = 3.0f;  // under the right pair
  TileMesh m;
  // 0 SW (0.5, 0.5), 1 SE (39.5, 0.5), 2 NE (39.5, 29.5), 3 NW (0.5, 29.5), 4 (20.5, 14.5).
  m.positions = {{0.5, 0.5, 0}, {39.5, 0.5, 0}, {39.5, 29.5, 0}, {0.5, 29.5, 0}, {20.5, 14.5, 0}};
  m.triangles = {{{0, 4, 3}}, {{1, 2, 4}}, {{0, 1, 4}}, {{4, 2, 3}}};
  const Rect region{0.5, 0.0, 60.0, 40.0};  // only its west line passes through vertices
  TileMesh atLines = m, everywhere = m;
  const RefineStats a = refineToMaxError(atLines, g, region, 0.5, true);
  const RefineStats b = refineToMaxError(everywhere, g, region, 0.5);
  EXPECT_GE(a.inserted, 1);
  EXPECT_GT(b.inserted, a.inserted);
  const VerticalError left = measureVerticalError(atLines, g, Rect{0.5, 0.0, 10.0, 40.0});
  const VerticalError right = measureVerticalError(atLines, g, Rect{30.0, 0.0, 60.0, 40.0});
  EXPECT_LE(left.max, 0.5);
  EXPECT_GT(right.max, 0.5);  // the simplifier's business, not the seams'
  EXPECT_LE(measureVerticalError(everywhere, g, region).max, 0.5);
}

TEST(RefineToMaxError, LeavesAGoodMeshAlone) {
  HeightGrid g = bumpyGrid(20, 20, 3);
  for (float& z : g.z) z = 1.0f;
  TileMesh m = coarseMesh(g);
  for (Vec3& p : m.positions) p.z = 1.0;
  const TileMesh copy = m;
  RefineStats stats = refineToMaxError(m, g, Rect{0, 0, 20, 20}, 0.01);
  EXPECT_EQ(stats.inserted, 0);
  EXPECT_EQ(m, copy);
}

// The same beside a boundary edge, where no triangle lies across (fuzzer
// finding in a 3D Tiles parent: a window border or hole outline of its
// welded children). Inside the triangle by a fraction of a micrometre, the
// centre itself becomes a vertex; beyond the edge (still within the
// rasteriser's slack) the edge cannot move, the vertex goes onto it, and
// when its centre is then still off by more than the bound it is reported
// unfixable instead of passing for fixed.
TEST(RefineToMaxError, PixelBesideABoundaryEdgeIsFixedOrReported) {
  for (const double offset : {+5e-7, -5e-7}) {  // the centre inside / beyond edge 0 -> 1
    SCOPED_TRACE("offset " + std::to_string(offset));
    const HeightGrid g = spikeGrid(4, 8, 1.0e5f);  // centre (4.5, 1.5)
    TileMesh m;
    // One triangle; its south edge runs at y = 1.5 - offset, past the spike.
    m.positions = {{0.5, 1.5 - offset, 0}, {9.5, 1.5 - offset, 0}, {4.5, 9.5, 0}};
    m.triangles = {{{0, 1, 2}}};
    const Rect region{0, 0, 10, 10};
    const RefineStats stats = refineToMaxError(m, g, region, 0.001);
    const VerticalError e = measureVerticalError(m, g, region);
    if (offset > 0) {
      EXPECT_EQ(stats.unfixable, 0);
      EXPECT_LE(e.max, 0.001 + 1e-9);
    } else {
      EXPECT_TRUE(stats.unfixable > 0 || e.max <= 0.001 + 1e-9) << "max " << e.max << " with nothing reported";
    }
    for (const Tri& t : m.triangles) EXPECT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0.0);
  }
}

}  // namespace
}  // namespace landmesh

namespace landmesh {
namespace {

// Found by the fuzzer: with kilometre pixels the rasteriser's slack (1e-6
// pixel) exceeded the absolute snap distance, and points were inserted near
// the same pixel forever. Every pixel is now tried at most once.
TEST(RefineToMaxError, TerminatesWithKilometrePixelsAndATightBound) {
  HeightGrid g;
  g.width = 16;
  g.height = 32;
  for (int i = 0; i < g.width; ++i) g.xs.push_back(1000.0 * (i + 0.5));
  for (int j = 0; j < g.height; ++j) g.ys.push_back(1000.0 * (g.height - j - 0.5));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> z(-50.0f, 3000.0f);
  for (int k = 0; k < g.width * g.height; ++k) g.z.push_back(z(rng));
  TileMesh m = coarseMesh(g);
  // Corners at their grid heights (a vertex's own height is never changed).
  m.positions[0].z = g.at(0, g.height - 1), m.positions[1].z = g.at(g.width - 1, g.height - 1);
  m.positions[2].z = g.at(g.width - 1, 0), m.positions[3].z = g.at(0, 0);
  const Rect region{0, 0, 16000, 32000};
  RefineStats stats = refineToMaxError(m, g, region, 0.001);
  EXPECT_LE(stats.inserted + stats.unfixable, 16 * 32) << stats.inserted << " " << stats.unfixable;
  EXPECT_GT(stats.inserted, 400) << stats.unfixable;
  EXPECT_LE(measureVerticalError(m, g, region).max, 0.001 + 1e-9);
  for (const Tri& t : m.triangles) EXPECT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0.0);
}

// A pixel centre a fraction of a micrometre beside an edge, under a spike
// (fuzzer finding): projecting it onto the edge moved the new vertex off
// the centre, and on a steep surface that left the centre far outside the
// bound. It is inserted at the centre itself, joined to the four corners.
TEST(RefineToMaxError, PixelBesideAnEdgeIsInsertedAtItsCentre) {
  const HeightGrid g = spikeGrid(2, 7, 1.0e6f);  // centre (2.5, 2.5)
  TileMesh m;
  // The diagonal a-c passes 2e-7 m above (2.5, 2.5).
  m.positions = {{0.5, 0.5, 0}, {9.5, 0.5, 0}, {9.5, 9.5 + 9e-7, 0}, {0.5, 9.5, 0}};
  m.triangles = {{{0, 1, 2}}, {{0, 2, 3}}};
  const Rect region{0, 0, 10, 10};
  const RefineStats stats = refineToMaxError(m, g, region, 0.001);
  EXPECT_EQ(stats.unfixable, 0);
  EXPECT_LE(measureVerticalError(m, g, region).max, 0.001 + 1e-9);
  for (const Tri& t : m.triangles) EXPECT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0.0);
}

}  // namespace
}  // namespace landmesh

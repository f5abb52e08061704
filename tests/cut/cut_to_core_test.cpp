#include "landmesh/cut/cut_to_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "landmesh/grid/grid_mesh.hpp"

namespace landmesh {
namespace {

// A random-height grid window of columns [c0, c1) and rows [r0, r1) of a
// virtual raster with 1 m pixels and height H pixels; heights depend only on
// the pixel, like a DSM shared by neighbouring windows.
HeightGrid window(int c0, int c1, int r0, int r1, int H, unsigned seed) {
  HeightGrid g;
  g.width = c1 - c0;
  g.height = r1 - r0;
  for (int c = c0; c < c1; ++c) g.xs.push_back(c + 0.5);
  for (int r = r0; r < r1; ++r) g.ys.push_back(H - r - 0.5);
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) {
      std::mt19937 rng(seed * 7919u + static_cast<unsigned>(r * 1000 + c));
      g.z.push_back(std::uniform_real_distribution<float>(0.0f, 20.0f)(rng));
    }
  return g;
}

double area2(const TileMesh& m) {
  double a = 0;
  for (const Tri& t : m.triangles) a += orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]);
  return a;
}

TEST(CutToCore, KeepsExactlyTheCoreArea) {
  HeightGrid g = window(0, 20, 0, 20, 20, 1);
  TileMesh m = buildGridMesh(g);
  Rect core{4.0, 3.0, 13.0, 15.0};  // pixel edges
  TileMesh cut = cutToCore(m, core, {true, true, true, true});
  EXPECT_NEAR(area2(cut), 2.0 * 9.0 * 12.0, 1e-9);
  for (const Vec3& p : cut.positions) {
    EXPECT_GE(p.x, core.xmin);
    EXPECT_LE(p.x, core.xmax);
    EXPECT_GE(p.y, core.ymin);
    EXPECT_LE(p.y, core.ymax);
  }
  for (const Tri& t : cut.triangles)
    EXPECT_GT(orient2d(cut.positions[t.v[0]], cut.positions[t.v[1]], cut.positions[t.v[2]]), 0.0);
}

// A fan whose centre lies a few micrometres beside the cut line (what an
// optimal-placement collapse can leave): every fan edge crossing the line
// would give its own seam point, all within micrometres of each other, and
// two such points print as one in a text file (a degenerate triangle). A
// vertex within `snap` of the line is moved onto it first, so the fan meets
// the line in one point.
TEST(CutToCore, VertexBesideTheLineSnapsOntoIt) {
  TileMesh m;
  const double line = 5.0;
  m.positions.push_back({line - 3e-6, 5.0, 1.0});  // the fan's centre
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    m.positions.push_back({line + 2 * std::cos(a), 5.0 + 2 * std::sin(a), 0.0});
  }
  for (int k = 0; k < n; ++k) m.triangles.push_back({{0, uint32_t(1 + k), uint32_t(1 + (k + 1) % n)}});
  const Rect core{line, 0.0, 10.0, 10.0};
  auto seamPoints = [&](const TileMesh& cut) {
    std::set<double> ys;
    for (const Vec3& p : cut.positions)
      if (p.x == line) ys.insert(p.y);
    return ys;
  };
  const TileMesh plain = cutToCore(m, core, {true, false, false, false});
  EXPECT_GT(seamPoints(plain).size(), 4u) << "the fan should cross the line in a cluster";
  const TileMesh snapped = cutToCore(m, core, {true, false, false, false}, 1e-5);
  const std::set<double> ys = seamPoints(snapped);
  for (auto it = ys.begin(); it != ys.end() && std::next(it) != ys.end(); ++it)
    EXPECT_GT(*std::next(it) - *it, 1e-3) << "seam points closer than a millimetre";
  for (const Tri& t : snapped.triangles)
    EXPECT_GT(orient2d(snapped.positions[t.v[0]], snapped.positions[t.v[1]], snapped.positions[t.v[2]]), 0.0);
  EXPECT_NEAR(area2(snapped), area2(plain), 1e-4);
}

// Two edges of one vertex far inside the core that cross the line a few
// nanometres apart (a sliver beyond the line, as the vertical cut leaves
// near a core corner): the clip alone gives two seam points that close, and
// the neighbour that takes them as stitching targets splits its boundary
// edge there into a zero-area triangle. With `snap`, seam points closer than
// it along the line and at the same height (to a millimetre) are one; at
// different heights (a wall crossing the line) both stay.
TEST(CutToCore, EdgesCrossingTheLineNanometresApartGiveOneSeamPoint) {
  for (const double wall : {0.0, 5.0}) {
    TileMesh m;
    const double line = 10.0;
    m.positions = {{5, 5, 1}, {5, 15, 2}, {5 + 2e-8, 15, 2 + wall}, {0, 15, 2}, {10, 15, 2}, {0, 5, 1}, {10, 5, 1}};
    m.triangles = {{{0, 2, 1}}, {{0, 1, 3}}, {{0, 4, 2}}, {{0, 3, 5}}, {{0, 6, 4}}};
    const Rect core{0.0, 0.0, 10.0, line};
    std::vector<Vec3> onLine;
    const TileMesh plain = cutToCore(m, core, {false, false, true, false});
    for (const Vec3& p : plain.positions)
      if (p.y == line) onLine.push_back(p);
    ASSERT_EQ(onLine.size(), 6u) << "the clip alone should give the nanometre pair";
    const TileMesh cut = cutToCore(m, core, {false, false, true, false}, 1e-5);
    std::vector<Vec3> seam;
    for (const Vec3& p : cut.positions)
      if (p.y == line) seam.push_back(p);
    std::sort(seam.begin(), seam.end(), [](const Vec3& a, const Vec3& b) { return a.x < b.x; });
    EXPECT_EQ(seam.size(), wall > 0 ? 6u : 5u) << "wall " << wall;
    for (std::size_t k = 0; k + 1 < seam.size(); ++k)
      if (std::fabs(seam[k + 1].z - seam[k].z) < 1e-3)
        EXPECT_GT(seam[k + 1].x - seam[k].x, 1e-5) << "seam points at one height closer than snap, wall " << wall;
    for (const Tri& t : cut.triangles)
      EXPECT_GT(orient2d(cut.positions[t.v[0]], cut.positions[t.v[1]], cut.positions[t.v[2]]), 0.0);
    EXPECT_NEAR(area2(cut), area2(plain), 1e-6);
  }
}

// The end of a seam on the window's outer border (where the neighbours'
// outlines meet the line) stays where it is when a seam point lies
// nanometres from it: the other point goes.
TEST(CutToCore, SeamEndOnTheWindowBorderStaysWhenAPointIsNanometresAway) {
  TileMesh m;
  m.positions = {{5, 5, 1}, {0, 5, 1}, {0, 15, 1}, {10 - 4e-8, 15, 1}, {10, 5, 1}, {10, 15, 1}};
  m.triangles = {{{0, 4, 3}}, {{4, 5, 3}}, {{0, 3, 2}}, {{0, 2, 1}}};
  const TileMesh plain = cutToCore(m, Rect{0.0, 0.0, 10.0, 10.0}, {false, false, true, false});
  const TileMesh cut = cutToCore(m, Rect{0.0, 0.0, 10.0, 10.0}, {false, false, true, false}, 1e-5);
  std::set<double> xs;
  for (const Vec3& p : cut.positions)
    if (p.y == 10.0) xs.insert(p.x);
  ASSERT_EQ(xs.size(), 4u);
  EXPECT_EQ(*xs.rbegin(), 10.0) << "the seam end moved";
  EXPECT_LT(*std::next(xs.rbegin()), 8.0) << "the point beside the seam end stayed";
  for (const Tri& t : cut.triangles)
    EXPECT_GT(orient2d(cut.positions[t.v[0]], cut.positions[t.v[1]], cut.positions[t.v[2]]), 0.0);
  EXPECT_NEAR(area2(cut), area2(plain), 1e-6);
}

TEST(CutToCore, InactiveSidesAreNotCut) {
  HeightGrid g = window(0, 10, 0, 10, 10, 2);
  TileMesh m = buildGridMesh(g);
  TileMesh cut = cutToCore(m, Rect{3.0, 3.0, 7.0, 7.0}, {true, false, false, false});
  EXPECT_NEAR(area2(cut), 2.0 * (9.5 - 3.0) * 9.0, 1e-9);
}

TEST(CutToCore, InterpolatesHeightOnTheLine) {
  // Plane z = 2x + y: cut points must lie on it.
  HeightGrid g = window(0, 6, 0, 6, 6, 3);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) g.z[g.index(c, r)] = static_cast<float>(2 * g.xs[c] + g.ys[r]);
  TileMesh cut = cutToCore(buildGridMesh(g), Rect{2.0, 2.0, 4.0, 4.0}, {true, true, true, true});
  for (const Vec3& p : cut.positions) EXPECT_NEAR(p.z, 2 * p.x + p.y, 1e-5);
}

std::set<std::tuple<double, double, double>> onLineX(const TileMesh& m, double x) {
  std::set<std::tuple<double, double, double>> s;
  for (const Vec3& p : m.positions)
    if (p.x == x) s.insert({p.x, p.y, p.z});
  return s;
}
std::set<std::tuple<double, double, double>> onLineY(const TileMesh& m, double y) {
  std::set<std::tuple<double, double, double>> s;
  for (const Vec3& p : m.positions)
    if (p.y == y) s.insert({p.x, p.y, p.z});
  return s;
}

// Four windows around a corner, cut at their shared core lines, must agree
// bit for bit on every seam vertex and on the corner itself.
TEST(CutToCore, NeighboursShareBitIdenticalSeamVertices) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const int H = 40, X = 17, Y = 21;  // core lines on pixel edges: x = 17, row 21 -> y = 19
    const double yLine = H - Y;
    const int mu = 1 + seed % 4;
    // NW, NE, SW, SE windows (in raster columns/rows).
    HeightGrid nw = window(0, X + mu, 0, Y + mu, H, seed), ne = window(X - mu, 40, 0, Y + mu, H, seed);
    HeightGrid sw = window(0, X + mu, Y - mu, 40, H, seed), se = window(X - mu, 40, Y - mu, 40, H, seed);
    TileMesh a = cutToCore(buildGridMesh(nw), Rect{0, yLine, double(X), double(H)}, {false, true, false, true});
    TileMesh b = cutToCore(buildGridMesh(ne), Rect{double(X), yLine, 40, double(H)}, {true, false, false, true});
    TileMesh c = cutToCore(buildGridMesh(sw), Rect{0, 0, double(X), yLine}, {false, true, true, false});
    TileMesh d = cutToCore(buildGridMesh(se), Rect{double(X), 0, 40, yLine}, {true, false, true, false});
    EXPECT_EQ(onLineX(a, X), onLineX(b, X)) << "seed " << seed;
    EXPECT_EQ(onLineX(c, X), onLineX(d, X)) << "seed " << seed;
    EXPECT_EQ(onLineY(a, yLine), onLineY(c, yLine)) << "seed " << seed;
    EXPECT_EQ(onLineY(b, yLine), onLineY(d, yLine)) << "seed " << seed;
    // The corner exists in all four and is the same point.
    auto corner = [&](const TileMesh& m) {
      for (const Vec3& p : m.positions)
        if (p.x == X && p.y == yLine) return p;
      ADD_FAILURE() << "no corner vertex";
      return Vec3{};
    };
    EXPECT_EQ(corner(a), corner(b));
    EXPECT_EQ(corner(a), corner(c));
    EXPECT_EQ(corner(a), corner(d));
  }
}

}  // namespace
}  // namespace landmesh

#include "landmesh/lod/border_lines.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "../simplify/simplify_test_support.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"

namespace landmesh {
namespace {

// (along, z) of the mesh's vertices on the line, sorted.
std::vector<std::pair<double, double>> pointsOn(const TileMesh& m, const SeamLine& line) {
  std::vector<uint8_t> used(m.positions.size(), 0);
  for (const Tri& t : m.triangles)
    for (uint32_t v : t.v) used[v] = 1;
  std::vector<std::pair<double, double>> out;
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (used[v] && line.contains(m.positions[v])) out.emplace_back(line.along(m.positions[v]), m.positions[v].z);
  std::sort(out.begin(), out.end());
  return out;
}

void expectValidTriangles(const TileMesh& m) {
  for (const Tri& t : m.triangles)
    ASSERT_GT(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]), 0.0);
}

std::vector<SeamLine> sidesOf(const HeightGrid& g) {
  return {{true, g.xs.front()}, {true, g.xs.back()}, {false, g.ys.front()}, {false, g.ys.back()}};
}

TEST(ProfileKeep, KeepsEndsAndPointsBeyondTheTolerance) {
  EXPECT_EQ(profileKeep({0, 1, 2, 3}, {0, 0, 0, 0}, 0.1), (std::vector<std::size_t>{0, 3}));
  EXPECT_EQ(profileKeep({0, 1, 2, 3, 4}, {0, 0, 1, 0, 0}, 0.5), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(profileKeep({0, 1, 2, 3, 4}, {0, 0, 1, 0, 0}, 1.0), (std::vector<std::size_t>{0, 4}));
  // A step: both corners of the step stay.
  EXPECT_EQ(profileKeep({0, 1, 2, 3, 4, 5}, {0, 0, 0, 5, 5, 5}, 0.1), (std::vector<std::size_t>{0, 2, 3, 5}));
  EXPECT_EQ(profileKeep({0}, {1}, 0.1), (std::vector<std::size_t>{0}));
}

TEST(BorderLines, APlaneKeepsOnlyItsCorners) {
  const HeightGrid g = test::makeGrid(9, 7, 0.5, [](int i, int j) { return 2.0f + 0.3f * i - 0.1f * j; });
  TileMesh m = buildGridMesh(g);
  const double area = test::projectedArea(m);
  const BorderLineStats s = simplifyBorderLines(m, sidesOf(g), 0.01);
  expectValidTriangles(m);
  EXPECT_NEAR(test::projectedArea(m), area, 1e-9);
  EXPECT_EQ(s.unremovable, 0);
  EXPECT_EQ(s.removed, 2 * (9 - 2) + 2 * (7 - 2));
  for (const SeamLine& line : sidesOf(g)) EXPECT_EQ(pointsOn(m, line).size(), 2u);
}

// Two tiles that share a line, with different triangles leaning on it
// (different interiors, each simplified on its own), make the same border.
TEST(BorderLines, NeighboursSharingALineKeepTheSamePoints) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    const int n = 40;
    const HeightGrid whole = test::scene(seed, 2 * n - 1, n, seed % 3 == 0);
    // (Holes stay off the shared column: a hole outline touching it from one
    // side only cannot happen at a seam, which crosses grid cells that both
    // tiles hold.)
    auto half = [&](int x0) {
      HeightGrid g = test::makeGrid(n, n, 1.0, [&](int i, int j) {
        const float z = whole.at(x0 + i, j);
        return std::abs(x0 + i - (n - 1)) <= 1 && std::isnan(z) ? 50.0f : z;
      });
      for (double& x : g.xs) x += x0;
      return g;
    };
    const HeightGrid left = half(0), right = half(n - 1);
    ASSERT_EQ(left.xs.back(), right.xs.front());
    SimplifyOptions so;
    so.maxError = 0.3;
    so.bordersSlide = false;
    TileMesh a = simplifyTile(left, buildGridMesh(left), so);
    so.maxError = 0.6;
    TileMesh b = simplifyTile(right, buildGridMesh(right), so);
    const double areaA = test::projectedArea(a), areaB = test::projectedArea(b);
    const SeamLine shared{true, left.xs.back()};
    ASSERT_EQ(pointsOn(a, shared), pointsOn(b, shared)) << "seed " << seed;
    const auto all = pointsOn(a, shared);
    const std::size_t before = all.size();
    const BorderLineStats sa = simplifyBorderLines(a, sidesOf(left), 0.5);
    const BorderLineStats sb = simplifyBorderLines(b, sidesOf(right), 0.5);
    EXPECT_EQ(sa.unremovable + sb.unremovable, 0) << "seed " << seed;
    EXPECT_EQ(pointsOn(a, shared), pointsOn(b, shared)) << "seed " << seed;
    EXPECT_LT(pointsOn(a, shared).size(), before) << "seed " << seed;
    expectValidTriangles(a);
    expectValidTriangles(b);
    EXPECT_NEAR(test::projectedArea(a), areaA, 1e-6 * areaA);
    EXPECT_NEAR(test::projectedArea(b), areaB, 1e-6 * areaB);
    // The kept points bound the profile: every dropped point is within the
    // tolerance of the kept polyline.
    const auto kept = pointsOn(a, shared);
    for (const auto& [t, z] : all) {
      auto hi = std::lower_bound(kept.begin(), kept.end(), std::make_pair(t, -HUGE_VAL));
      if (hi == kept.end() || hi == kept.begin() || hi->first == t) continue;
      auto lo = std::prev(hi);
      const double zl = lo->second + (t - lo->first) / (hi->first - lo->first) * (hi->second - lo->second);
      EXPECT_LE(std::fabs(zl - z), 0.5 + 1e-9) << "seed " << seed << " at " << t;
    }
  }
}


// The most triangles covering one point (points off every edge): 1 for a
// height field without overlap.
int maxCover(const TileMesh& m, double x0, double y0, double x1, double y1) {
  int worst = 0;
  for (double y = y0 + 0.0137; y < y1; y += 0.31)
    for (double x = x0 + 0.0291; x < x1; x += 0.29) {
      const Vec3 p{x, y, 0};
      int n = 0;
      for (const Tri& t : m.triangles) {
        const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
        n += orient2d(a, b, p) > 0 && orient2d(b, c, p) > 0 && orient2d(c, a, p) > 0;
      }
      worst = std::max(worst, n);
    }
  return worst;
}

int boundaryVertices(const TileMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) directed[{t.v[k], t.v[(k + 1) % 3]}]++;
  int n = 0;
  for (const auto& [e, c] : directed) n += !directed.count({e.second, e.first});
  return n;
}

TEST(BorderLines, HoleOutlinesShrinkWithoutOverlapOrFlips) {
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    // A ring-shaped hole around an island narrower than the tolerance (a
    // chord of the outer outline would cross the island), pixel staircases
    // of small random holes, and a narrow strip between two holes.
    HeightGrid g = test::scene(seed, 48, 40, true);
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        const double r = std::hypot(i - 20.0, j - 18.0);
        if ((r > 4.5 && r < 6.5) || (i >= 31 && i <= 32 && j >= 5 && j <= 30) || (i >= 36 && i <= 37 && j >= 5 && j <= 30))
          g.z[g.index(i, j)] = NAN;
      }
    TileMesh m = buildGridMesh(g);
    const int before = boundaryVertices(m);
    const double area = test::projectedArea(m);
    const BorderLineStats s = simplifyBorderLines(m, sidesOf(g), 0.5, 0.8);
    expectValidTriangles(m);
    EXPECT_GT(s.removedFromHoles, 0) << "seed " << seed;
    EXPECT_LT(boundaryVertices(m), before) << "seed " << seed;
    EXPECT_EQ(maxCover(m, 0, 0, 48 * 0.2, 40 * 0.2), 1) << "seed " << seed;
    // Holes move by at most the tolerance: the area changes by at most the
    // outline's length times it (loosely: the holes' perimeters < 400 m).
    EXPECT_NEAR(test::projectedArea(m), area, 0.8 * 40.0) << "seed " << seed;
    // The window's border is untouched.
    for (const SeamLine& line : sidesOf(g)) EXPECT_GE(pointsOn(m, line).size(), 2u);
  }
}

}  // namespace
}  // namespace landmesh

// The row kernels of core/triangle_raster.hpp (two pixels at a time where
// SSE2 is there) against their scalar definitions, bit for bit, and the
// row-span rasteriser against the inside test.
#include "landmesh/core/triangle_raster.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "core/raster_row_support.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::bitsOf;
using test::randomRow;
using test::Row;

TEST(TriangleRasterRows, MatchTheirScalarDefinitionsBitForBit) {
  std::mt19937_64 rng(20261218);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 23;
    const Row r = randomRow(rng, n, trial % 3 == 0 ? 0.0 : 0.2);
    std::uniform_int_distribution<int> pick(0, n - 1);
    int c0 = pick(rng), c1 = pick(rng);
    if (c0 > c1) std::swap(c0, c1);
    if (trial % 7 == 0) c1 = c0 - 1;  // an empty span
    double maxDev = 0, maxPlane = 0;
    std::vector<double> best(n), bestScalar(n);
    for (int c = 0; c < n; ++c) best[c] = bestScalar[c] = (c % 4 == 0) ? INFINITY : 0.05 * c;
    for (int c = c0; c <= c1; ++c) {
      const double d1 = std::fabs(r.base + r.plane.gx * r.xs[c] - double(r.z[c]));
      maxDev = d1 > maxDev ? d1 : maxDev;
      const double d2 = std::fabs(r.plane.at(r.xs[c], r.y) - double(r.z[c]));
      maxPlane = d2 > maxPlane ? d2 : maxPlane;
      if (!std::isnan(r.z[c])) bestScalar[c] = std::min(bestScalar[c], d2);
    }
    EXPECT_EQ(bitsOf(rowMaxDeviation(r.xs.data(), r.z.data(), c0, c1, r.base, r.plane.gx)), bitsOf(maxDev))
        << "trial " << trial << " span " << c0 << ".." << c1;
    EXPECT_EQ(bitsOf(rowMaxPlaneDeviation(r.xs.data(), r.z.data(), c0, c1, r.plane, r.y)), bitsOf(maxPlane))
        << "trial " << trial;
    rowMinPlaneDeviation(r.xs.data(), r.z.data(), c0, c1, r.plane, r.y, best.data());
    for (int c = 0; c < n; ++c) ASSERT_EQ(bitsOf(best[c]), bitsOf(bestScalar[c])) << "trial " << trial << " col " << c;
  }
}

TEST(TriangleRasterRows, AllNanRowIsZero) {
  const std::vector<double> xs = {0, 1, 2, 3, 4, 5};
  const std::vector<float> z(6, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(rowMaxDeviation(xs.data(), z.data(), 0, 5, 1.0, 2.0), 0.0);
  const TrianglePlane plane{0.0, 0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(rowMaxPlaneDeviation(xs.data(), z.data(), 0, 5, plane, 1.0), 0.0);
  std::vector<double> best(6, 7.0);
  rowMinPlaneDeviation(xs.data(), z.data(), 0, 5, plane, 1.0, best.data());
  for (double b : best) EXPECT_EQ(b, 7.0);
}

// forEachPixelRowInTriangle visits every pixel centre inside the closed
// triangle once (each row once, one span), none clearly outside.
TEST(TriangleRaster, RowSpansMatchTheInsideTest) {
  const HeightGrid g = test::makeGrid(40, 30, 0.5, [](int, int) { return 0.0f; });
  const GridFrame f = GridFrame::of(g);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-2, 22), uy(-2, 17);
  for (int k = 0; k < 300; ++k) {
    Vec3 a{ux(rng), uy(rng), 0}, b{ux(rng), uy(rng), 0}, c{ux(rng), uy(rng), 0};
    if (k % 5 == 0) a = {g.xs[3], g.ys[4], 0}, b = {g.xs[20], g.ys[4], 0}, c = {g.xs[3], g.ys[25], 0};  // on centres
    if (orient2d(a, b, c) < 0) std::swap(b, c);
    if (!(orient2d(a, b, c) > 1e-6)) continue;
    std::set<std::pair<int, int>> seen;
    std::set<int> rows;
    forEachPixelRowInTriangle(g, f, a, b, c, [&](int row, int lo, int hi) {
      EXPECT_TRUE(rows.insert(row).second) << "row visited twice";
      EXPECT_LE(lo, hi);
      for (int col = lo; col <= hi; ++col) seen.insert({col, row});
      return true;
    });
    const double eps = 1e-3;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        const Vec3 p{g.xs[i], g.ys[j], 0};
        const double len[3] = {std::hypot(b.x - a.x, b.y - a.y), std::hypot(c.x - b.x, c.y - b.y),
                               std::hypot(a.x - c.x, a.y - c.y)};
        const double s[3] = {orient2d(a, b, p) / len[0], orient2d(b, c, p) / len[1], orient2d(c, a, p) / len[2]};
        const bool inside = s[0] >= 0 && s[1] >= 0 && s[2] >= 0;
        const bool outside = s[0] < -eps || s[1] < -eps || s[2] < -eps;
        if (inside) EXPECT_TRUE(seen.count({i, j})) << "missed centre " << i << "," << j << " triangle " << k;
        if (outside) EXPECT_FALSE(seen.count({i, j})) << "extra centre " << i << "," << j << " triangle " << k;
      }
  }
}

}  // namespace
}  // namespace landmesh

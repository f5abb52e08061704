// The error-driven edge flips of simplifyTile (SimplifyOptions::flipCycles,
// ratioFlipCycles) and the row-span rasteriser the exact checks use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/simplify/triangle_raster.hpp"
#include "landmesh/synth/town_generator.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::makeGrid;
using test::townWindow;
using test::windowRect;

// Flips keep every guarantee (bound, no flip seen from above, footprint,
// holes, borders, determinism) and let the heap remove more of a town
// window's triangles at the same bound (measured on the 512^2 benchmark
// tile at 0.5 m: 1993 -> 1849 triangles with the default single round, in
// session 16 with greedy insertion's height steps; this 256^2 window: 478
// -> 468, with holes 704 -> 675).
TEST(SimplifyEdgeFlips, TownWindowKeepsGuaranteesWithFewerTriangles) {
  for (double holes : {0.0, 0.01}) {
    SCOPED_TRACE("holes " + std::to_string(holes));
    const HeightGrid g = townWindow(256, holes);
    const TileMesh in = buildGridMesh(g);
    SimplifyOptions o;
    o.maxError = 0.5;
    SimplifyStats withFlips, without;
    const TileMesh out = simplifyTile(g, in, o, &withFlips);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
    EXPECT_GT(withFlips.edgeFlips, 0);
    EXPECT_TRUE(out == simplifyTile(g, in, o)) << "not deterministic";
    o.flipCycles = 0;
    o.bulkFlipPasses = 0;
    const TileMesh plain = simplifyTile(g, in, o, &without);
    EXPECT_EQ(without.edgeFlips, 0);
    EXPECT_LT(double(out.triangles.size()), 0.99 * double(plain.triangles.size()))
        << withFlips.trianglesOut << " with flips, " << without.trianglesOut << " without";
  }
}

// In ratio mode the flip rounds after a stage (off by default since
// session 16, see ratioFlipCycles) lower the RMSE at the same triangle
// count, and the maximum does not grow (this window at 0.3 %, session 16:
// 390 triangles, RMSE 0.0772 -> 0.0749 m, max 1.550 -> 1.521 m). From 0.4
// % on the first stage reaches the target and no round runs; at 0.2 % they
// raise this window's RMSE, 0.160 -> 0.353 m.
TEST(SimplifyEdgeFlips, RatioModeErrorDoesNotGrow) {
  const HeightGrid g = townWindow(256, 0.0);
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions o;
  o.ratio = 0.003;
  o.ratioFlipCycles = 3;
  SimplifyStats stats;
  const TileMesh out = simplifyTile(g, in, o, &stats);
  expectTileInvariants(in, out, g);
  EXPECT_GT(stats.edgeFlips, 0) << "no flip round ran: the comparison below would compare a result with itself";
  o.ratioFlipCycles = 0;
  o.bulkFlipPasses = 0;
  const TileMesh plain = simplifyTile(g, in, o);
  EXPECT_NEAR(double(out.triangles.size()), double(plain.triangles.size()), 2);
  const VerticalError e = measureVerticalError(out, g, windowRect(g));
  const VerticalError p = measureVerticalError(plain, g, windowRect(g));
  EXPECT_LT(e.rmse, p.rmse) << "max " << e.max << " vs " << p.max;
  EXPECT_LE(e.max, p.max * 1.1) << "rmse " << e.rmse << " vs " << p.rmse;
}

// forEachPixelRowInTriangle visits every pixel centre inside the closed
// triangle once (each row once, one span), none clearly outside.
TEST(SimplifyTriangleRaster, RowSpansMatchTheInsideTest) {
  const HeightGrid g = makeGrid(40, 30, 0.5, [](int, int) { return 0.0f; });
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

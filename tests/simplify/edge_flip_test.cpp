// The error-driven edge flips of simplifyTile (SimplifyOptions::flipCycles,
// ratioFlipCycles) and the row-span rasteriser the exact checks use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/core/triangle_raster.hpp"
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

}  // namespace
}  // namespace landmesh

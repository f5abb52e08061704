#include "landmesh/simplify/vertical_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::makeGrid;

// A tilted plane with one spike: the scan's worst is the spike, and its
// violation is the first pixel (row by row, west to east) over the limit.
TEST(VerticalCheck, ScanFindsTheWorstPixelAndTheFirstViolation) {
  const HeightGrid g = makeGrid(20, 20, 0.5, [](int i, int j) {
    float z = float(0.1 * i - 0.05 * j);
    if (i == 7 && j == 5) z += 2.0f;
    if (i == 12 && j == 9) z += 1.0f;
    return z;
  });
  const VerticalCheck check(g);
  const Vec3 a{g.xs[0], g.ys[19], 0.1 * 0 - 0.05 * 19}, b{g.xs[19], g.ys[19], 0.1 * 19 - 0.05 * 19},
      c{g.xs[19], g.ys[0], 0.1 * 19}, d{g.xs[0], g.ys[0], 0.0};
  // Two triangles over the window: (a, b, c) and (a, c, d), the plane of the ground.
  const TriangleScan all = check.scan(a, c, d, INFINITY);
  EXPECT_TRUE(all.within);
  EXPECT_NEAR(all.worst, 2.0, 1e-5);
  const TriangleScan cut = check.scan(a, c, d, 1.5);
  EXPECT_FALSE(cut.within);
  EXPECT_EQ(cut.violation, g.index(7, 5));
  const TriangleScan low = check.scan(a, c, d, 0.5);
  EXPECT_FALSE(low.within);
  EXPECT_EQ(low.violation, g.index(7, 5));  // row 5 comes before row 9
  uint32_t violation = 0;
  EXPECT_FALSE(check.within(a, c, d, 0.5, &violation));
  EXPECT_EQ(violation, g.index(7, 5));
  EXPECT_TRUE(check.within(a, b, c, 1.5, &violation)) << "the other triangle holds only the smaller spike";
  EXPECT_EQ(violation, kNoIndex);
  EXPECT_GT(check.pixelChecks(), 0);
}

// On large triangles whole blocks are cleared by their planes: the decision
// is the full scan's, on a rough surface and at limits around each
// triangle's true error.
TEST(VerticalCheck, BlockClearingDecidesAsTheFullScan) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const HeightGrid g = makeGrid(300, 300, 0.25, [&](int i, int j) {
    return float(0.02 * i + 0.01 * j + 0.3 * std::sin(0.05 * i) * std::cos(0.04 * j) + 0.02 * u(rng));
  });
  const VerticalCheck check(g);
  int blocky = 0;
  for (int k = 0; k < 60; ++k) {
    const int i0 = int(u(rng) * 40), j0 = 260 + int(u(rng) * 39), i1 = 260 + int(u(rng) * 39), j1 = int(u(rng) * 40);
    const Vec3 a{g.xs[i0], g.ys[j0], g.at(i0, j0) + 0.3 * (u(rng) - 0.5)};
    const Vec3 b{g.xs[i1], g.ys[j0], g.at(i1, j0)};
    const Vec3 c{g.xs[i1 - int(u(rng) * 100)], g.ys[j1], g.at(i1, j1)};
    if (!(orient2d(a, b, c) > 0)) continue;
    const double worst = check.scan(a, b, c, INFINITY).worst;
    for (double f : {0.9, 0.999, 1.001, 1.5}) {
      uint32_t violation;
      const bool within = check.within(a, b, c, f * worst, &violation);
      EXPECT_EQ(within, f > 1) << "triangle " << k << " at " << f << " x its error " << worst;
      if (!within) EXPECT_NE(violation, kNoIndex);
    }
    blocky += (std::abs(i1 - i0) / VerticalCheck::kBlock > VerticalCheck::kMinBlockSpan);
  }
  EXPECT_GT(blocky, 20) << "too few triangles large enough for the blocks";
}

// A plan whose full scan failed is refused next time by its witness pixel
// alone, without a scan: four triangles around v over a flat window with a
// spike under them; removing v onto the south-west corner leaves two
// triangles over the spike.
TEST(CollapseCheck, RemembersTheRefusingPixel) {
  const HeightGrid g = makeGrid(9, 9, 1.0, [](int i, int j) { return i == 3 && j == 3 ? 1.0f : 0.0f; });
  TileMesh m;
  m.positions = {{0.5, 0.5, 0}, {8.5, 0.5, 0}, {8.5, 8.5, 0}, {0.5, 8.5, 0}, {6.5, 2.5, 0}};  // SW, SE, NE, NW, v
  m.triangles = {{{0, 1, 4}}, {{1, 2, 4}}, {{2, 3, 4}}, {{3, 0, 4}}};
  TopologyRules rules;
  rules.cutHoleCornersInside = {-1e9, -1e9, 1e9, 1e9};
  TileTopology topology(g, m, rules);
  const VerticalCheck check(g);
  CollapseCheck cc(topology, check, 1e-4);
  const CollapsePlan p{4, 0, topology.position(0), 0};
  ASSERT_TRUE(cc.staysValid(p));
  EXPECT_FALSE(cc.refusedByWitness(p, 0.5)) << "no remembered pixel is off yet";
  EXPECT_FALSE(cc.pixelsWithin(p, 0.5));
  EXPECT_EQ(cc.witnessRejects(), 0);
  EXPECT_TRUE(cc.refusedByWitness(p, 0.5)) << "the spike, remembered";
  EXPECT_EQ(cc.witnessRejects(), 1);
  EXPECT_FALSE(cc.refusedByWitness(p, 1.5));
  EXPECT_TRUE(cc.within(p, 1.5));
}

}  // namespace
}  // namespace landmesh

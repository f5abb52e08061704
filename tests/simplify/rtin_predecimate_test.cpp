#include "landmesh/simplify/rtin_predecimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::expectConforming;
using test::expectTileInvariants;
using test::makeGrid;
using test::scene;
using test::windowRect;

TEST(SimplifyRtinPredecimate, ConformingBoundedSameFootprint) {
  for (uint32_t seed = 1; seed <= 4; ++seed)
    for (bool holes : {false, true})
      for (double bound : {0.05, 0.3, 1.0}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " holes " + std::to_string(holes) + " bound " +
                     std::to_string(bound));
        const HeightGrid g = scene(seed, 70 + 13 * seed, 61 + 9 * seed, holes);
        const TileMesh in = buildGridMesh(g);
        PredecimateOptions o;
        o.bound = bound;
        o.maxBlock = seed % 2 ? 256 : 16;
        TileMesh out;
        std::vector<uint32_t> kept;
        ASSERT_TRUE(predecimateGridMesh(g, in, &out, o, nullptr, &kept));
        expectTileInvariants(in, out, g);
        expectConforming(in, out, g);
        EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, bound);
        EXPECT_EQ(measureVerticalError(out, g, windowRect(g)).samples, measureVerticalError(in, g, windowRect(g)).samples);
        EXPECT_LT(out.triangles.size(), in.triangles.size());
        ASSERT_EQ(kept.size(), out.positions.size());
        for (std::size_t v = 0; v < kept.size(); ++v) EXPECT_TRUE(in.positions[kept[v]] == out.positions[v]);
        // Without the grid mesh: the same bytes, with colour and without.
        for (double colorTolerance : {0.0, 0.1}) {
          o.colorTolerance = colorTolerance;
          TileMesh viaMesh, viaGrid;
          std::vector<uint32_t> keptMesh, keptGrid;
          ASSERT_TRUE(predecimateGridMesh(g, in, &viaMesh, o, nullptr, &keptMesh));
          ASSERT_TRUE(predecimateGrid(g, &viaGrid, o, nullptr, &keptGrid));
          EXPECT_TRUE(viaGrid == viaMesh);
          EXPECT_EQ(keptGrid, keptMesh);
        }
      }
}

TEST(SimplifyRtinPredecimate, PlaneBecomesFewTrianglesAndColourEdgeIsKept) {
  // 65 x 65 pixels = one 64-cell block: an exact plane is two triangles.
  HeightGrid g = makeGrid(65, 65, 0.2, [](int i, int j) { return float(3 + 0.1 * i - 0.05 * j); });
  const TileMesh in = buildGridMesh(g);
  TileMesh out;
  PredecimateOptions o;
  o.bound = 0.01;
  ASSERT_TRUE(predecimateGridMesh(g, in, &out, o));
  EXPECT_EQ(out.triangles.size(), 2u);
  // A colour edge splits the triangles around it only with a colour tolerance.
  g.colors.assign(g.z.size(), Rgb{0.5f, 0.5f, 0.5f});
  for (int j = 20; j < 40; ++j)
    for (int i = 20; i < 40; ++i) g.colors[g.index(i, j)] = {0.9f, 0.1f, 0.1f};
  const TileMesh inC = buildGridMesh(g);
  TileMesh plain, coloured;
  ASSERT_TRUE(predecimateGridMesh(g, inC, &plain, o));
  o.colorTolerance = 0.1;
  ASSERT_TRUE(predecimateGridMesh(g, inC, &coloured, o));
  EXPECT_EQ(plain.triangles.size(), 2u);
  EXPECT_GT(coloured.triangles.size(), 40u);
  expectConforming(inC, coloured, g);
}

TEST(SimplifyRtinPredecimate, RejectsAMeshThatIsNotTheGridMesh) {
  const HeightGrid g = makeGrid(20, 20, 0.2, [](int i, int) { return float(i); });
  TileMesh in = buildGridMesh(g);
  in.positions[5].z += 1;
  TileMesh out;
  EXPECT_FALSE(predecimateGridMesh(g, in, &out, PredecimateOptions{}));
}

// simplifyTile on windows large enough for the pre-decimation and the block
// bounds: every guarantee holds, and the result matches the heap-only path
// in bound (not in bytes).
TEST(SimplifyTile, PredecimatedTilesKeepInvariantsAndErrorBound) {
  for (uint32_t seed = 1; seed <= 2; ++seed) {
    const HeightGrid g = scene(seed, 150 + 17 * seed, 130 + 11 * seed, seed == 2);
    const TileMesh in = buildGridMesh(g);
    for (double maxError : {0.1, 0.5}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " maxError " + std::to_string(maxError));
      SimplifyOptions o;
      o.maxError = maxError;
      SimplifyStats st;
      const TileMesh out = simplifyTile(g, in, o, &st);
      EXPECT_GT(st.trianglesAfterPredecimation, 0);
      EXPECT_LT(st.trianglesOut, st.trianglesAfterPredecimation);
      expectTileInvariants(in, out, g);
      EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, maxError);
      EXPECT_TRUE(out == simplifyTile(g, in, o)) << "not deterministic";
    }
    // Ratio mode reaches what the heap alone reaches (hole outlines are
    // locked, so a hole-rich window may stop above the target), within 5 %.
    SimplifyOptions r;
    r.ratio = 0.02;
    r.bulkStage = BulkStage::kOff;
    SimplifyStats heapOnly;
    simplifyTile(g, in, r, &heapOnly);
    r.bulkStage = BulkStage::kAuto;
    SimplifyStats st;
    const TileMesh out = simplifyTile(g, in, r, &st);
    expectTileInvariants(in, out, g);
    EXPECT_LE(st.trianglesOut, std::max<int64_t>(heapOnly.trianglesOut * 105 / 100, std::llround(0.02 * double(in.triangles.size()))))
        << "seed " << seed << " after pre " << st.trianglesAfterPredecimation << " heap " << st.heapCollapses
        << " heap only " << heapOnly.trianglesOut;
  }
}

}  // namespace
}  // namespace landmesh

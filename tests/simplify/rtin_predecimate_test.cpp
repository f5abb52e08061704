#include "landmesh/simplify/rtin_predecimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::makeGrid;
using test::windowRect;

// Rolling ground, boxes, a rough patch (trees), noise and nodata holes.
HeightGrid scene(uint32_t seed, int w, int h, bool holes) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<float> noise(std::size_t(w) * h);
  for (float& n : noise) n = float((u(rng) - 0.5) * 0.05);
  std::vector<uint8_t> hole(noise.size(), 0);
  if (holes)
    for (int k = 0; k < w * h / 150; ++k) {
      const int x = int(u(rng) * (w - 1)), y = int(u(rng) * (h - 1));
      hole[y * w + x] = hole[y * w + x + 1] = hole[(y + 1) * w + x] = 1;
    }
  const int bx = int(u(rng) * w / 2), by = int(u(rng) * h / 2);
  HeightGrid g = makeGrid(w, h, 0.2, [&](int i, int j) {
    if (hole[j * w + i]) return NAN;
    double z = 50 + 1.5 * std::sin(0.04 * i) + std::cos(0.03 * j);
    if (i >= bx && i < bx + 30 && j >= by && j < by + 20) z += 6 + 0.1 * (i - bx);
    if (i > w * 3 / 4 && j > h * 3 / 4) z += 3 * u(rng);
    return float(z + noise[j * w + i]);
  });
  g.colors.resize(g.z.size());
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      g.colors[g.index(i, j)] = i < w / 2 ? Rgb{0.2f, 0.6f, 0.2f} : Rgb{0.7f, 0.7f, 0.7f};
  return g;
}

// No T-junction: every directed edge without a twin lies on the window
// border or on an edge of the grid mesh that has no twin either (a hole).
void expectConforming(const TileMesh& in, const TileMesh& out, const HeightGrid& g) {
  auto key = [](const Vec3& p, const Vec3& q) { return std::make_pair(std::make_pair(p.x, p.y), std::make_pair(q.x, q.y)); };
  auto openEdges = [&](const TileMesh& m) {
    std::map<std::pair<std::pair<double, double>, std::pair<double, double>>, int> e;
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) ++e[key(m.positions[t.v[k]], m.positions[t.v[(k + 1) % 3]])];
    std::vector<std::pair<Vec3, Vec3>> open;
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = m.positions[t.v[k]];
        const Vec3& q = m.positions[t.v[(k + 1) % 3]];
        EXPECT_EQ(e[key(p, q)], 1) << "duplicate directed edge";
        if (!e.count(key(q, p))) open.push_back({p, q});
      }
    return open;
  };
  const auto inOpen = openEdges(in);
  std::map<std::pair<std::pair<double, double>, std::pair<double, double>>, int> inSet;
  for (const auto& [p, q] : inOpen) inSet[key(p, q)] = 1;
  const double xw = g.xs.front(), xe = g.xs.back(), yn = g.ys.front(), ys = g.ys.back();
  int bad = 0;
  for (const auto& [p, q] : openEdges(out)) {
    const bool border = (p.x == q.x && (p.x == xw || p.x == xe)) || (p.y == q.y && (p.y == yn || p.y == ys));
    if (!border && !inSet.count(key(p, q))) ++bad;
  }
  EXPECT_EQ(bad, 0) << "open edges inside the footprint (T-junctions or cracks)";
}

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
    r.predecimate = false;
    SimplifyStats heapOnly;
    simplifyTile(g, in, r, &heapOnly);
    r.predecimate = true;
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

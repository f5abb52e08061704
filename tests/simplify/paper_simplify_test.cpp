#include "landmesh/simplify/paper_simplify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <utility>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::makeGrid;
using test::windowRect;

constexpr double kInf = std::numeric_limits<double>::infinity();

SimplifyOptions paper(double maxError) {
  SimplifyOptions o;
  o.method = SimplifyMethod::kPaper;
  o.maxError = maxError;
  return o;
}

// A 200 x 120 window at 0.5 m: tilted ground with a flat-roofed house on
// it (planar regions) and, east of column 150, woodland (rough heights, a
// complex object).
HeightGrid groundAndWoodland(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  HeightGrid g = makeGrid(200, 120, 0.5, [&](int i, int j) {
    double z = 40 + 0.03 * i + 0.01 * j;
    if (i >= 30 && i < 60 && j >= 40 && j < 70) z += 6;
    if (i >= 150) z += 4 + 3 * u(rng);
    return float(z);
  });
  g.colors.resize(g.z.size());
  for (int j = 0; j < 120; ++j)
    for (int i = 0; i < 200; ++i) g.colors[g.index(i, j)] = i < 150 ? Rgb{0.5f, 0.5f, 0.5f} : Rgb{0.1f, 0.5f, 0.1f};
  return g;
}

// Triangles whose three corners lie in the window's west part, x < xmax.
int64_t trianglesWestOf(const TileMesh& m, double xmax) {
  int64_t n = 0;
  for (const Tri& t : m.triangles) {
    bool west = true;
    for (uint32_t v : t.v) west = west && m.positions[v].x < xmax;
    n += west;
  }
  return n;
}

TEST(PaperStages, ErrorModeIsOneStageFromTheComplexObjects) {
  const std::vector<PaperStage> s = planPaperStages(paper(0.4));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].bound, 0.4);
  EXPECT_FALSE(s[0].heapFromAll);
}

TEST(PaperStages, RatioModeDoublesTheBoundThenTakesEveryPair) {
  SimplifyOptions o = paper(0.5);
  o.ratio = 0.01;
  const std::vector<PaperStage> s = planPaperStages(o);
  std::vector<double> bounds;
  for (const PaperStage& p : s) bounds.push_back(p.bound);
  std::vector<double> expected;
  for (double b = kRatioFirstBound; b < kRatioLastBound; b *= 2) expected.push_back(b);
  expected.push_back(kInf);
  EXPECT_EQ(bounds, expected);
  for (std::size_t k = 0; k + 1 < s.size(); ++k) EXPECT_FALSE(s[k].heapFromAll);
  EXPECT_TRUE(s.back().heapFromAll);
}

// The paper's split: the planar ground and roof go through the bucket
// queue, many pairs per bucket, down to a few triangles; the woodland
// through the heap; every pixel within the bound; no bulk stage, flips or
// refit.
TEST(PaperMethod, PlanarRegionsGoThroughTheBucketQueueComplexObjectsThroughTheHeap) {
  const HeightGrid g = groundAndWoodland(1);
  const TileMesh in = buildGridMesh(g);
  SimplifyStats st;
  const TileMesh out = simplifyTile(g, in, paper(0.3), &st);
  expectTileInvariants(in, out, g);
  test::expectConforming(in, out, g);
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.3);
  // The ground and the roof but the house's walls (two pixels wide) and
  // the ground's column beside the woodland are planar.
  EXPECT_GT(st.planarVertices, 150 * 120 - 4 * (30 + 30) * 2 - 120);
  EXPECT_LE(st.planarVertices, 150 * 120);
  EXPECT_GT(st.bucketCollapses, 0.97 * double(st.planarVertices));
  EXPECT_LT(20 * st.bucketSteps, st.bucketCollapses);
  EXPECT_EQ(st.bucketPasses, 1);
  EXPECT_GT(st.heapCollapses, 0);
  EXPECT_EQ(st.trianglesAfterPredecimation, 0);
  EXPECT_EQ(st.edgeFlips, 0);
  // Ground and house, 150 x 120 pixels: a few triangles.
  EXPECT_LT(trianglesWestOf(out, 149 * 0.5), 40);
}

// Holes stay holes and outlines exact; the bound holds; simplifyGrid gives
// the bytes simplifyTile does.
TEST(PaperMethod, KeepsHolesAndTheBoundOnScenes) {
  for (uint32_t seed : {2u, 5u}) {
    SCOPED_TRACE(seed);
    const HeightGrid g = test::scene(seed, 150, 130, true);
    const TileMesh in = buildGridMesh(g);
    for (double bound : {0.1, 0.5}) {
      SimplifyStats a, b;
      const TileMesh out = simplifyTile(g, in, paper(bound), &a);
      expectTileInvariants(in, out, g);
      EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, bound);
      EXPECT_GT(a.bucketCollapses, 0);
      EXPECT_TRUE(simplifyGrid(g, paper(bound), &b) == out);
      EXPECT_EQ(a.trianglesIn, b.trianglesIn);
    }
  }
}

// Ratio mode ends at the target, within rounding (with holes, where
// their outlines allow it).
TEST(PaperMethod, RatioModeStopsAtTheTarget) {
  for (const auto& [holes, ratio] : {std::pair{true, 0.05}, std::pair{false, 0.01}}) {
    SCOPED_TRACE(ratio);
    const HeightGrid g = test::scene(11, 120, 100, holes);
    const TileMesh in = buildGridMesh(g);
    SimplifyOptions o = paper(0.5);
    o.ratio = ratio;
    SimplifyStats st;
    const TileMesh out = simplifyTile(g, in, o, &st);
    expectTileInvariants(in, out, g);
    const int64_t target = std::llround(ratio * double(in.triangles.size()));
    EXPECT_LE(st.trianglesOut, target);
    EXPECT_GE(st.trianglesOut, target - 2);
    EXPECT_GT(st.bucketCollapses, 0);
  }
}

// Colour is part of the error in the bucket queue's cheap error too: on
// flat ground with a red square, a ratio run keeps the square's colour far
// better with it than without.
TEST(PaperMethod, ColourOrdersTheContractions) {
  const int n = 160, lo = n / 3, hi = 2 * n / 3;
  HeightGrid g = makeGrid(n, n, 0.2, [](int, int) { return 10.0f; });
  g.colors.resize(g.z.size());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      g.colors[g.index(i, j)] = (i >= lo && i < hi && j >= lo && j < hi) ? Rgb{0.9f, 0.1f, 0.1f} : Rgb{0.5f, 0.5f, 0.5f};
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions o = paper(0.5);
  o.ratio = 0.002;
  SimplifyStats st;
  const TileMesh withColour = simplifyTile(g, in, o, &st);
  expectTileInvariants(in, withColour, g);
  EXPECT_EQ(st.planarVertices, n * n);
  o.colorWeight = 0;
  const TileMesh noColour = simplifyTile(g, in, o);
  expectTileInvariants(in, noColour, g);
  const double with = test::colourRmse(withColour, g), without = test::colourRmse(noColour, g);
  EXPECT_LT(with, 0.6 * without) << with << " with colour, " << without << " without";
}

// Window borders that do not slide (3D Tiles parents) take qem, as with
// greedy.
TEST(PaperMethod, LockedBordersFallBackToQem) {
  const HeightGrid g = test::scene(3, 60, 50, false);
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions o = paper(0.3);
  o.bordersSlide = false;
  o.bulkStage = BulkStage::kOff;
  SimplifyStats st;
  const TileMesh out = simplifyTile(g, in, o, &st);
  SimplifyOptions qem = o;
  qem.method = SimplifyMethod::kImproved;
  EXPECT_TRUE(simplifyTile(g, in, qem) == out);
}

// The same bytes on any thread, with another window simplified beside it.
TEST(PaperMethod, DeterministicAcrossThreads) {
  const HeightGrid g = test::scene(4, 150, 130, true);
  const HeightGrid other = test::townWindow(150, 0.01);
  const TileMesh first = simplifyGrid(g, paper(0.5));
  TileMesh a, b;
  std::thread ta([&] { a = simplifyGrid(g, paper(0.5)); });
  std::thread tb([&] { b = simplifyGrid(other, paper(0.5)); });
  ta.join();
  tb.join();
  EXPECT_TRUE(a == first);
  EXPECT_GT(b.triangles.size(), 0u);
}

}  // namespace
}  // namespace landmesh

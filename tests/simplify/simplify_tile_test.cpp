#include "landmesh/simplify/simplify_tile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <thread>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/cut/cut_to_core.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/collapse_heap.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "simplify/simplify_test_support.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

using test::expectTileInvariants;
using test::makeGrid;
using test::windowRect;

SimplifyOptions errorMode(double maxError) {
  SimplifyOptions o;
  o.maxError = maxError;
  return o;
}

TEST(SimplifyTile, TiltedPlaneCollapsesToTwoTriangles) {
  const HeightGrid g = makeGrid(12, 9, 0.5, [](int i, int j) { return float(0.25 * i - 0.125 * j + 7.0); });
  const TileMesh in = buildGridMesh(g);
  SimplifyStats st;
  const TileMesh out = simplifyTile(g, in, errorMode(0.01), &st);
  EXPECT_EQ(out.triangles.size(), 2u);
  EXPECT_EQ(out.positions.size(), 4u);
  EXPECT_EQ(st.trianglesIn, 176);
  EXPECT_EQ(st.trianglesOut, 2);
  expectTileInvariants(in, out, g);
  EXPECT_LT(measureVerticalError(out, g, windowRect(g)).max, 1e-5);
}

TEST(SimplifyTile, StepEdgeSurvives) {
  const HeightGrid g = makeGrid(20, 16, 0.2, [](int i, int) { return i < 10 ? 100.0f : 104.0f; });
  const TileMesh in = buildGridMesh(g);
  const TileMesh out = simplifyTile(g, in, errorMode(0.05));
  expectTileInvariants(in, out, g);
  const VerticalError e = measureVerticalError(out, g, windowRect(g));
  EXPECT_EQ(e.samples, 20 * 16);
  EXPECT_LE(e.max, 0.05);
  // Two flat sides joined by one strip of wall triangles: a handful remain.
  EXPECT_LE(out.triangles.size(), 12u);
  EXPECT_GE(out.triangles.size(), 4u);
}

TEST(SimplifyTile, SingleSpikeSurvivesTightMaxError) {
  const HeightGrid g = makeGrid(15, 15, 0.2, [](int i, int j) { return i == 7 && j == 6 ? 53.0f : 50.0f; });
  const TileMesh in = buildGridMesh(g);
  const TileMesh out = simplifyTile(g, in, errorMode(0.1));
  expectTileInvariants(in, out, g);
  bool spike = false;
  for (const Vec3& p : out.positions) spike |= p.x == g.xs[7] && p.y == g.ys[6] && p.z == 53.0;
  EXPECT_TRUE(spike);
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.1);
  EXPECT_LE(out.triangles.size(), 10u);
  // With a loose bound the spike may go.
  const TileMesh loose = simplifyTile(g, in, errorMode(5.0));
  EXPECT_EQ(loose.triangles.size(), 2u);
}

TEST(SimplifyTile, StraightHoleOutlinesSimplifyAndKeepTheFootprint) {
  // A tilted plane with a 10 x 6 pixel nodata rectangle: the hole's outline
  // runs through the valid pixel centres around it (straight sides, one
  // diagonal edge cutting each corner). Its vertices on straight sides go;
  // its eight corners stay, and the covered pixel centres do not change.
  const HeightGrid g = makeGrid(40, 30, 0.5, [](int i, int j) {
    if (i >= 15 && i < 25 && j >= 12 && j < 18) return NAN;
    return float(0.25 * i - 0.125 * j + 7.0);
  });
  const TileMesh in = buildGridMesh(g);
  for (bool slide : {true, false}) {
    SCOPED_TRACE(slide ? "borders slide" : "borders locked");
    SimplifyOptions o = errorMode(0.01);
    o.bordersSlide = slide;
    o.cutHoleCorners = false;  // see HoleCornersBentIntoTheHole... for the corners
    const TileMesh out = simplifyTile(g, in, o);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.01);
    int outline = 0;
    for (const Vec3& p : out.positions) {
      const double i = p.x / 0.5 - 0.5, j = (30 * 0.5 - p.y) / 0.5 - 0.5;
      outline += i >= 13.5 && i <= 25.5 && j >= 10.5 && j <= 18.5;
    }
    if (slide) EXPECT_EQ(outline, 8) << "straight outline vertices should go, corners stay";
    else EXPECT_GT(outline, 8) << "with borders locked every boundary vertex stays";
  }
}

TEST(SimplifyTile, DiagonalHoleOutlinesKeepTheFootprintOnUnevenCentres) {
  // A diamond hole: its outline runs along lattice diagonals. Evenly spaced,
  // the vertices along them may go; with unevenly spaced centres (as a
  // clipped last block makes them) lattice diagonals are not straight and
  // the outline must stay.
  for (bool even : {true, false}) {
    SCOPED_TRACE(even ? "even" : "uneven");
    HeightGrid g = makeGrid(60, 60, 0.5, [](int i, int j) {
      if (std::abs(i - 30) + std::abs(j - 30) < 8) return NAN;
      return float(0.25 * i - 0.125 * j + 7.0);
    });
    if (!even)
      for (int i = 0; i < g.width; ++i) g.xs[i] += 0.1 * std::sin(0.7 * i);
    const TileMesh in = buildGridMesh(g);
    const TileMesh out = simplifyTile(g, in, errorMode(0.01));
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.01);
  }
}

TEST(SimplifyTile, HoleCornersBentIntoTheHoleAreCutOverTrianglesWithoutCentres) {
  // A nodata rectangle turned by atan(1/3) in a tilted plane: its grid-mesh
  // outline is a staircase of axis and diagonal steps. Corners bent into the hole go
  // where the triangle they cut off holds no pixel centre, so the outline
  // keeps fewer vertices than with the polygon kept exactly; the covered
  // pixel centres stay the same and nothing overlaps either way.
  const HeightGrid g = makeGrid(50, 50, 0.5, [](int i, int j) {
    // A rectangle turned by atan(1/3): its outline is a staircase.
    const double u = (3.0 * (i - 24) + (j - 26)) / std::sqrt(10.0), v = (-(i - 24) + 3.0 * (j - 26)) / std::sqrt(10.0);
    if (std::fabs(u) < 11 && std::fabs(v) < 5) return NAN;
    return float(0.25 * i - 0.125 * j + 7.0);
  });
  const TileMesh in = buildGridMesh(g);
  auto outlineVertices = [&](const TileMesh& m) {
    int n = 0;
    for (const Vec3& p : m.positions) {
      const double i = p.x / 0.5 - 0.5, j = (50 * 0.5 - p.y) / 0.5 - 0.5;
      n += (i - 24) * (i - 24) + (j - 26) * (j - 26) < 15 * 15;
    }
    return n;
  };
  int kept[2] = {0, 0};
  for (bool cut : {false, true}) {
    SCOPED_TRACE(cut ? "corners cut" : "outline kept");
    SimplifyOptions o = errorMode(0.01);
    o.cutHoleCorners = cut;
    const TileMesh out = simplifyTile(g, in, o);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.01);
    kept[cut] = outlineVertices(out);
    if (!cut) EXPECT_NEAR(test::projectedArea(out), test::projectedArea(in), 1e-9 * test::projectedArea(in));
    else EXPECT_GT(test::projectedArea(out), test::projectedArea(in) + 1.0) << "no corner was cut";
  }
  EXPECT_LT(kept[1], kept[0] * 3 / 4) << kept[1] << " outline vertices with cuts, " << kept[0] << " without";
  // Only inside cutHoleCornersInside: the west half of the window holds
  // about half the hole; there the outline is cut, elsewhere it is kept.
  SimplifyOptions o = errorMode(0.01);
  o.cutHoleCornersInside = {0.0, 0.0, 12.0, 25.0};
  const TileMesh half = simplifyTile(g, in, o);
  expectTileInvariants(in, half, g);
  const int halfKept = outlineVertices(half);
  EXPECT_GT(halfKept, kept[1]);
  EXPECT_LT(halfKept, kept[0]);
  o.cutHoleCornersInside = {0.0, 0.0, 1.0, 1.0};
  EXPECT_TRUE(simplifyTile(g, in, o).triangles == [&] {
    SimplifyOptions k = errorMode(0.01);
    k.cutHoleCorners = false;
    return simplifyTile(g, in, k).triangles;
  }()) << "a cut outside the rectangle";
}

TEST(SimplifyTile, OverlapCheckSeesTrianglesOverlapping) {
  // The invariant check itself: two triangles overlapping seen from above.
  const HeightGrid g = makeGrid(8, 8, 1.0, [](int, int) { return 0.0f; });
  TileMesh m;
  m.positions = {{0.5, 0.5, 0}, {6.5, 0.5, 0}, {0.5, 6.5, 0}, {1.5, 1.5, 0}, {7.5, 1.5, 0}, {1.5, 7.5, 0}};
  m.triangles = {{{0, 1, 2}}};
  EXPECT_EQ(test::overlapSamples(m, g), 0);
  m.triangles.push_back({{3, 4, 5}});
  EXPECT_GT(test::overlapSamples(m, g), 0);
}

// A rough random scene: rolling ground, boxes (buildings), a spike field
// (trees), noise, nodata holes, random colours; heights in metres.
HeightGrid randomScene(uint32_t seed, int w, int h, double holeFraction) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  struct Box { int x0, y0, x1, y1; float z; };
  std::vector<Box> boxes;
  for (int k = 0; k < 6; ++k) {
    const int x0 = int(u(rng) * w), y0 = int(u(rng) * h);
    boxes.push_back({x0, y0, x0 + 3 + int(u(rng) * 15), y0 + 3 + int(u(rng) * 15), float(3 + u(rng) * 10)});
  }
  std::vector<float> noise(static_cast<std::size_t>(w) * h);
  for (float& n : noise) n = float((u(rng) - 0.5) * 0.06);
  std::vector<uint8_t> hole(noise.size(), 0);
  for (int k = 0; k < int(holeFraction * w * h / 4); ++k) {
    const int x = int(u(rng) * (w - 1)), y = int(u(rng) * (h - 1));
    hole[y * w + x] = hole[y * w + x + 1] = hole[(y + 1) * w + x] = 1;
  }
  const double phase = u(rng) * 6;
  HeightGrid g = makeGrid(w, h, 0.25, [&](int i, int j) {
    if (hole[j * w + i]) return NAN;
    double z = 200 + 2 * std::sin(0.05 * i + phase) + 1.5 * std::cos(0.07 * j);
    for (const Box& b : boxes)
      if (i >= b.x0 && i < b.x1 && j >= b.y0 && j < b.y1) z += b.z;
    if ((i * 7 + j * 13) % 97 == 0) z += 4;
    return float(z + noise[j * w + i]);
  });
  g.colors.resize(g.z.size());
  for (Rgb& c : g.colors) c = {float(u(rng)), float(u(rng)), float(u(rng))};
  return g;
}

// Random rough scenes in both stop modes, on windows large enough for the
// bulk stage (the path every full tile takes) and on two small ones (the
// heap and the bucket queue from the grid mesh).
TEST(SimplifyTile, RandomTilesKeepInvariantsAndErrorBound) {
  for (SimplifyMethod method : {SimplifyMethod::kImproved, SimplifyMethod::kGreedy})
    for (uint32_t seed = 1; seed <= 8; ++seed) {
      const bool small = seed > 6;
      const HeightGrid g = small ? randomScene(seed, 45 + 7 * seed, 40 + 5 * seed, seed % 2 ? 0.03 : 0.0)
                                 : randomScene(seed, 128 + 9 * seed, 128 + 5 * seed, seed % 2 ? 0.03 : 0.0);
      const TileMesh in = buildGridMesh(g);
      const int64_t samples = measureVerticalError(in, g, windowRect(g)).samples;
      for (double maxError : {0.05, 0.3, 1.0, 0.0}) {
        const bool ratio = maxError == 0.0;
        SCOPED_TRACE("method " + std::to_string(int(method)) + " seed " + std::to_string(seed) +
                     (ratio ? " ratio 0.02" : " maxError " + std::to_string(maxError)));
        SimplifyOptions o = errorMode(maxError);
        if (ratio) o.ratio = 0.02;
        o.method = method;
        SimplifyStats st;
        const TileMesh out = simplifyTile(g, in, o, &st);
        expectTileInvariants(in, out, g);
        const VerticalError e = measureVerticalError(out, g, windowRect(g));
        EXPECT_EQ(e.samples, samples);
        if (!ratio) EXPECT_LE(e.max, maxError);
        EXPECT_LT(st.trianglesOut, st.trianglesIn);
        if (method == SimplifyMethod::kImproved) EXPECT_EQ(st.trianglesAfterPredecimation > 0, !small);
      }
    }
}

// When the cheapest placement of an edge fails the bound, the heap tries
// the edge's other valid placements before refusing it: on a town window
// (walls, where the quadric's optimal point leaves a wall that an endpoint
// keeps) about a quarter of the heap's collapses happen that way (the bulk
// mesh already follows the walls); with holes, whose outlines leave the
// heap many more small collapses of its own, about one in fifty. Each
// within the bound.
TEST(SimplifyTile, HeapFallsBackToTheNextPlacementWithinTheBound) {
  struct Case {
    double holes, lo, hi;  // the share of heap collapses made at a fallback placement
  };
  for (const Case& c : {Case{0.0, 0.2, 0.35}, Case{0.02, 0.015, 0.03}}) {
    SCOPED_TRACE("holes " + std::to_string(c.holes));
    const HeightGrid g = test::townWindow(256, c.holes);
    const TileMesh in = buildGridMesh(g);
    SimplifyStats st;
    const TileMesh out = simplifyTile(g, in, errorMode(0.5), &st);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
    const double share = double(st.placementFallbacks) / double(st.heapCollapses);
    EXPECT_GE(share, c.lo) << st.placementFallbacks << " of " << st.heapCollapses << " heap collapses";
    EXPECT_LE(share, c.hi) << st.placementFallbacks << " of " << st.heapCollapses << " heap collapses";
  }
}

// Placements off the lattice (the quadric's optimum) land micrometres
// beside pixel edges at walls; where such an edge is a cut line
// (cutLines), the vertex goes onto it instead, within the bound.
TEST(SimplifyTile, PlacementsBesideACutLineLandOnIt) {
  const HeightGrid g = test::townWindow(256, 0.0);
  const GridFrame f = GridFrame::of(g);
  const double snap = kCutLineSnapPixels * f.dx;
  const TileMesh in = buildGridMesh(g);
  const TileMesh free = simplifyTile(g, in, errorMode(0.5));
  // Vertical pixel edges (x = x0 + (k + 1/2) dx, where the pipeline cuts)
  // with a vertex beside them.
  std::vector<double> edges;
  for (const Vec3& p : free.positions) {
    const double e = f.x0 + (std::round((p.x - f.x0) / f.dx - 0.5) + 0.5) * f.dx;
    if (p.x != e && std::fabs(p.x - e) < snap && e > g.xs.front() && e < g.xs.back()) edges.push_back(e);
  }
  ASSERT_FALSE(edges.empty()) << "no vertex beside a pixel edge to test with";
  // (A line changes the collapses near it: the vertex that was beside it
  // may end elsewhere, so some of the lines, not each, get a vertex on.)
  int lines = 0, linesWithAVertexOn = 0;
  for (std::size_t k = 0; k < edges.size(); k += std::max<std::size_t>(1, edges.size() / 6)) {
    const double e = edges[k];
    SCOPED_TRACE("line x = " + std::to_string(e));
    SimplifyOptions o = errorMode(0.5);
    o.cutLines = Rect{e, -SimplifyOptions::kUnbounded, SimplifyOptions::kUnbounded, SimplifyOptions::kUnbounded};
    const TileMesh out = simplifyTile(g, in, o);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
    int beside = 0, on = 0;
    for (const Vec3& p : out.positions) {
      beside += p.x != e && std::fabs(p.x - e) < snap;
      on += p.x == e;
    }
    EXPECT_EQ(beside, 0);
    ++lines;
    linesWithAVertexOn += on > 0;
  }
  EXPECT_GE(2 * linesWithAVertexOn, lines) << linesWithAVertexOn << " of " << lines << " lines got a vertex on them";
}

// kGreedy is greedy insertion alone: the same bound as kImproved on a town
// window, with more triangles (the exact heap's collapses and flips are
// what it leaves out), and the bulk stage's mesh exactly.
TEST(SimplifyTile, GreedyMethodIsTheBulkStageAlone) {
  const HeightGrid g = test::townWindow(272, 0.0);
  SimplifyOptions greedy = errorMode(0.5), qem = errorMode(0.5);
  greedy.method = SimplifyMethod::kGreedy;
  SimplifyStats sg, sq;
  const TileMesh out = simplifyGrid(g, greedy, &sg);
  const TileMesh reference = simplifyGrid(g, qem, &sq);
  expectTileInvariants(buildGridMesh(g), out, g);
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
  EXPECT_GT(sg.trianglesOut, sq.trianglesOut);
  EXPECT_LT(sg.trianglesOut, sg.trianglesIn / 20);
  EXPECT_EQ(sg.trianglesOut, sq.trianglesAfterPredecimation);
  EXPECT_EQ(sg.heapCollapses + sg.bucketCollapses + sg.edgeFlips, 0);
  TileMesh bulk;
  GreedyInsertionOptions gio;
  gio.bound = 0.5;
  gio.stepTolerance = greedyStepTolerance(0.5);
  gio.startBlock = kBulkStartBlock;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &bulk, gio));
  EXPECT_TRUE(out == bulk);
  // At a bound of a few centimetres the step tolerance stays at its floor
  // (kGreedyStepMinimum), not kGreedyStepFactor x bound.
  greedy.maxError = gio.bound = 0.05;
  const TileMesh fine = simplifyGrid(g, greedy);
  gio.stepTolerance = kGreedyStepMinimum;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &bulk, gio));
  EXPECT_TRUE(fine == bulk);
  gio.stepTolerance = kGreedyStepFactor * 0.05;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &bulk, gio));
  EXPECT_FALSE(fine == bulk) << "the floor made no difference here: the test shows nothing";
}

// Where greedy insertion may not run, kGreedy is kImproved: locked
// boundaries (3D Tiles parents) and unevenly spaced centres.
TEST(SimplifyTile, GreedyMethodFallsBackWhereGreedyInsertionCannotRun) {
  HeightGrid uneven = test::scene(4, 150, 130, false);
  uneven.xs.back() -= 0.3 * (uneven.xs[1] - uneven.xs[0]);
  const HeightGrid even = test::scene(2, 140, 150, true);
  for (const HeightGrid* g : std::initializer_list<const HeightGrid*>{&uneven, &even}) {
    SimplifyOptions greedy = errorMode(0.3), qem = errorMode(0.3);
    greedy.method = SimplifyMethod::kGreedy;
    if (g == &even) greedy.bordersSlide = qem.bordersSlide = false;
    const TileMesh in = buildGridMesh(*g);
    const TileMesh out = simplifyTile(*g, in, greedy);
    EXPECT_TRUE(out == simplifyTile(*g, in, qem));
    expectTileInvariants(in, out, *g);
  }
}

// A bound below the bulk stage's rounding floor (fuzzer finding: 4.8e-8 m
// left at --max-error 1e-12): the bound still holds, whatever stage runs.
TEST(SimplifyTile, BoundsBelowAMicrometreHold) {
  const HeightGrid g = makeGrid(130, 130, 0.2, [](int i, int j) { return float(5e-8 * ((i * 7 + j * 13) % 5)); });
  const TileMesh in = buildGridMesh(g);
  for (double maxError : {1e-12, 3e-8, 2e-7}) {
    SCOPED_TRACE("maxError " + std::to_string(maxError));
    const TileMesh out = simplifyTile(g, in, errorMode(maxError));
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, maxError);
  }
}

// (kGreedy without nodata: greedy insertion starts from every grid cell
// next to a nodata pixel, and cannot go below that.)
TEST(SimplifyTile, RatioModeStopsAtTarget) {
  for (SimplifyMethod method : {SimplifyMethod::kImproved, SimplifyMethod::kPlainHeap, SimplifyMethod::kGreedy}) {
    const HeightGrid g = randomScene(11, 80, 70, method == SimplifyMethod::kGreedy ? 0.0 : 0.02);
    const TileMesh in = buildGridMesh(g);
    SimplifyOptions o;
    o.ratio = 0.05;
    o.method = method;
    SimplifyStats st;
    const TileMesh out = simplifyTile(g, in, o, &st);
    expectTileInvariants(in, out, g);
    const int64_t target = std::llround(0.05 * double(in.triangles.size()));
    EXPECT_LE(st.trianglesOut, target);
    EXPECT_GE(st.trianglesOut, target - 2);
  }
}

// Ratio mode with the part of the window the caller keeps (the pipeline's
// core): the target is the share of the grid triangles in that part, and
// what the cut keeps of the result stays within it (without the region the
// overlap's triangles and the cut's pieces went on top: 10-18 % over in the
// pipeline).
TEST(SimplifyTile, RatioRegionBudgetsWhatTheCutKeeps) {
  const HeightGrid g = test::townWindow(272, 0.0);
  const double px = 0.2;
  const Rect core{8 * px, 8 * px, 264 * px, 264 * px};  // on pixel edges, 8 pixels in
  int64_t gridInCore = 0;
  const TileMesh grid = buildGridMesh(g);
  for (const Tri& t : grid.triangles) {
    const Vec3 &a = grid.positions[t.v[0]], &b = grid.positions[t.v[1]], &c = grid.positions[t.v[2]];
    const double x = (a.x + b.x + c.x) / 3, y = (a.y + b.y + c.y) / 3;
    gridInCore += inCoreHalfOpen(core, x, y);
  }
  EXPECT_EQ(gridTrianglesInCore(g, core), gridInCore);
  for (double ratio : {0.01, 0.03}) {
    SCOPED_TRACE("ratio " + std::to_string(ratio));
    SimplifyOptions o;
    o.ratio = ratio;
    const TileMesh whole = simplifyGrid(g, o);
    o.ratioRegion = core;
    const TileMesh out = simplifyGrid(g, o);
    test::expectTileInvariants(grid, out, g);
    const CutSides all{true, true, true, true};
    const double budget = ratio * double(gridInCore);
    const auto kept = double(cutToCore(out, core, all, kCutSnapPixels * px).triangles.size());
    EXPECT_LE(kept, budget);
    EXPECT_GE(kept, 0.85 * budget);
    EXPECT_GT(double(cutToCore(whole, core, all, kCutSnapPixels * px).triangles.size()), kept);
  }
}

TEST(SimplifyTile, PlainHeapKeepsInvariantsAndBound) {
  const HeightGrid g = randomScene(5, 60, 50, 0.03);
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions o = errorMode(0.3);
  o.method = SimplifyMethod::kPlainHeap;
  const TileMesh out = simplifyTile(g, in, o);
  expectTileInvariants(in, out, g);
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.3);
}

// The same bytes whatever thread runs it while another tile is simplified
// beside it (no state shared between calls), and the bytes pinned for this
// version (as tests/cli/robustness_test.cpp pins the pipeline's tiles): a
// change of them must be deliberate.
TEST(SimplifyTile, DeterministicAcrossThreadsAndPinned) {
  const HeightGrid g = randomScene(3, 150, 140, 0.03);
  const HeightGrid other = test::townWindow(200, 0.01);
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions ratio;
  ratio.ratio = 0.01;
  struct Case {
    const char* name;
    SimplifyOptions options;
    uint64_t pinned;
  };
  for (const Case& c : {Case{"max-error 0.2", errorMode(0.2), 0x12f925f1f09ffba1ull}, Case{"ratio 0.01", ratio, 0x7276a235b9392670ull}}) {
    SCOPED_TRACE(c.name);
    const TileMesh here = simplifyTile(g, in, c.options);
    TileMesh there, beside;
    std::thread a([&] { there = simplifyTile(g, in, c.options); });
    std::thread b([&] { beside = simplifyGrid(other, c.options); });
    a.join();
    b.join();
    EXPECT_TRUE(here == there);
    EXPECT_FALSE(beside.triangles.empty());
    EXPECT_EQ(test::meshHash(here), c.pinned) << std::hex << test::meshHash(here);
  }
}

// Flat ground, a red square on grey: in ratio mode colour orders the
// collapses, and its term keeps the square's colours apart (in the small
// window, vertices along its outline); without colour (colorWeight 0)
// nothing marks the outline and the vertices' colours show it far worse.
// Under and over
// kBulkMinPixels (the bulk stage finds nothing to insert on flat ground, so
// the heap starts from the grid mesh either way).
TEST(SimplifyTile, ColourEdgeOnFlatGroundSurvives) {
  for (int n : {24, 160}) {
    SCOPED_TRACE(std::to_string(n) + " x " + std::to_string(n));
    const int lo = n / 3, hi = 2 * n / 3;
    HeightGrid g = makeGrid(n, n, 0.2, [](int, int) { return 10.0f; });
    g.colors.resize(g.z.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        g.colors[g.index(i, j)] = (i >= lo && i < hi && j >= lo && j < hi) ? Rgb{0.9f, 0.1f, 0.1f} : Rgb{0.5f, 0.5f, 0.5f};
    const TileMesh in = buildGridMesh(g);
    // Vertices within a pixel of the square's outline, off its inside.
    auto nearOutline = [&](const TileMesh& m) {
      int count = 0;
      for (const Vec3& p : m.positions) {
        const double i = p.x / 0.2 - 0.5, j = (n * 0.2 - p.y) / 0.2 - 0.5;
        const bool band = i > lo - 1.5 && i < hi + 0.5 && j > lo - 1.5 && j < hi + 0.5;
        const bool inside = i > lo + 0.5 && i < hi - 1.5 && j > lo + 0.5 && j < hi - 1.5;
        count += band && !inside;
      }
      return count;
    };
    SimplifyOptions o;
    o.ratio = n < 100 ? 0.05 : 0.002;
    const TileMesh withColour = simplifyTile(g, in, o);
    expectTileInvariants(in, withColour, g);
    o.colorWeight = 0;
    const TileMesh noColour = simplifyTile(g, in, o);
    expectTileInvariants(in, noColour, g);
    // The colour the vertices show: with the term, much nearer the picture.
    const double with = test::colourRmse(withColour, g), without = test::colourRmse(noColour, g);
    EXPECT_LT(with, (n < 100 ? 0.9 : 0.6) * without) << with << " with colour, " << without << " without";
    if (n < 100) {
      EXPECT_GE(nearOutline(withColour), 4) << "the red square's outline should keep vertices";
      EXPECT_LE(nearOutline(noColour), 1);
    }
  }
}

void checkRealTile(const std::string& dsm, const std::string& ortho) {
  HeightGrid g;
  ASSERT_TRUE(test::readDsm(dsm, ortho, &g));
  const TileMesh in = buildGridMesh(g);
  for (SimplifyMethod method : {SimplifyMethod::kImproved, SimplifyMethod::kGreedy}) {
    for (double maxError : {0.1, 0.5}) {
      SCOPED_TRACE("method " + std::to_string(int(method)) + " maxError " + std::to_string(maxError));
      SimplifyOptions o = errorMode(maxError);
      o.method = method;
      SimplifyStats st;
      const TileMesh out = simplifyTile(g, in, o, &st);
      expectTileInvariants(in, out, g);
      EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, maxError);
      if (maxError >= 0.5) EXPECT_LT(st.trianglesOut, st.trianglesIn / 2);
    }
    SimplifyOptions o;
    o.ratio = 0.005;
    o.method = method;
    const TileMesh out = simplifyTile(g, in, o);
    expectTileInvariants(in, out, g);
  }
}

TEST(SimplifyTile, RealBresseVillage) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  LANDMESH_REQUIRE_SHARED(ortho, "ign-bresse-village/ortho_rgb_050cm_filled.tif");
  checkRealTile(dsm, ortho);
}

TEST(SimplifyTile, RealMontpellierCentre) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-montpellier-centre/dsm_050cm_holes.tif");
  checkRealTile(dsm, "");
}

}  // namespace
}  // namespace landmesh

namespace landmesh {
namespace {

// simplifyGrid builds no grid mesh when the bulk stage can start from the
// grid, and must still give the bytes simplifyTile gives on the grid mesh:
// with and without nodata (which falls back to the mesh), both stop
// criteria, colour on and off, the plain heap, windows too small for the
// bulk stage, unevenly spaced centres (greedy insertion refuses them).
TEST(SimplifyGrid, SameBytesAsSimplifyTileOfTheGridMesh) {
  std::vector<std::pair<std::string, HeightGrid>> grids;
  for (uint32_t seed = 1; seed <= 3; ++seed)
    for (bool holes : {false, true}) {
      grids.push_back({"seed " + std::to_string(seed) + (holes ? " holes" : ""),
                       test::scene(seed, 120 + 31 * seed, 140 + 7 * seed, holes)});
      grids.push_back({"small seed " + std::to_string(seed) + (holes ? " holes" : ""),
                       test::scene(seed, 30 + seed, 25 + 2 * seed, holes)});
    }
  HeightGrid uneven = test::scene(4, 150, 130, false);
  uneven.xs.back() -= 0.3 * (uneven.xs[1] - uneven.xs[0]);
  grids.push_back({"uneven", uneven});
  const std::string filled = test::sharedData("ign-bresse-village/dsm_050cm_filled.tif");
  if (!filled.empty()) {
    HeightGrid real;
    ASSERT_TRUE(test::readDsm(filled, test::sharedData("ign-bresse-village/ortho_rgb_050cm_filled.tif"), &real));
    grids.push_back({"bresse filled", real});
  }
  std::vector<std::pair<std::string, SimplifyOptions>> options(8);
  options[0].first = "default";
  options[1].first = "ratio";
  options[1].second.ratio = 0.01;
  options[2].first = "no colour";
  options[2].second.colorWeight = 0;
  options[3].first = "plain heap";
  options[3].second.method = SimplifyMethod::kPlainHeap;
  options[4].first = "tiny bound";
  options[4].second.maxError = 1e-12;
  options[5].first = "greedy";
  options[5].second.method = SimplifyMethod::kGreedy;
  options[6].first = "greedy ratio";
  options[6].second.method = SimplifyMethod::kGreedy;
  options[6].second.ratio = 0.01;
  options[7].first = "paper";
  options[7].second.method = SimplifyMethod::kPaper;
  for (const auto& [gname, g] : grids)
    for (const auto& [oname, o] : options) {
      if ((o.method == SimplifyMethod::kPlainHeap || o.method == SimplifyMethod::kPaper) && g.width > 40)
        continue;  // slow, and the same path
      SCOPED_TRACE(gname + ", " + oname);
      SimplifyStats a, b;
      const TileMesh viaMesh = simplifyTile(g, buildGridMesh(g), o, &a);
      const TileMesh viaGrid = simplifyGrid(g, o, &b);
      EXPECT_TRUE(viaGrid == viaMesh);
      EXPECT_EQ(a.trianglesIn, b.trianglesIn);
      EXPECT_EQ(a.trianglesOut, b.trianglesOut);
      EXPECT_EQ(a.trianglesAfterPredecimation, b.trianglesAfterPredecimation);
    }
}

}  // namespace
}  // namespace landmesh

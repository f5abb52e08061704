#include "landmesh/simplify/simplify_tile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/cut/cut_to_core.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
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

TEST(SimplifyTile, RandomTilesKeepInvariantsAndErrorBound) {
  for (SimplifyMethod method : {SimplifyMethod::kImproved, SimplifyMethod::kGreedy})
    for (uint32_t seed = 1; seed <= 6; ++seed) {
      const HeightGrid g = randomScene(seed, 45 + 7 * seed, 40 + 5 * seed, seed % 2 ? 0.03 : 0.0);
      const TileMesh in = buildGridMesh(g);
      for (double maxError : {0.05, 0.3, 1.0}) {
        SCOPED_TRACE("method " + std::to_string(int(method)) + " seed " + std::to_string(seed) + " maxError " +
                     std::to_string(maxError));
        SimplifyOptions o = errorMode(maxError);
        o.method = method;
        SimplifyStats st;
        const TileMesh out = simplifyTile(g, in, o, &st);
        expectTileInvariants(in, out, g);
        const VerticalError e = measureVerticalError(out, g, windowRect(g));
        EXPECT_EQ(e.samples, measureVerticalError(in, g, windowRect(g)).samples);
        EXPECT_LE(e.max, maxError);
        EXPECT_LT(st.trianglesOut, st.trianglesIn);
      }
    }
}

// When the cheapest placement of an edge fails the bound, the heap tries
// the edge's other valid placements before refusing it: on a town window
// (walls, where the quadric's optimal point leaves a wall that an endpoint
// keeps) many collapses happen that way, each within the bound (the
// 512^2 benchmark tile: 3213 of 4592 in session 15; with greedy
// insertion's height steps, whose bulk mesh already follows the walls,
// this window 106 of 392, with holes 124 of 5771), with and without holes.
TEST(SimplifyTile, HeapFallsBackToTheNextPlacementWithinTheBound) {
  for (double holes : {0.0, 0.02}) {
    SCOPED_TRACE("holes " + std::to_string(holes));
    const HeightGrid g = test::townWindow(256, holes);
    const TileMesh in = buildGridMesh(g);
    SimplifyStats st;
    const TileMesh out = simplifyTile(g, in, errorMode(0.5), &st);
    expectTileInvariants(in, out, g);
    EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
    EXPECT_GT(st.placementFallbacks, st.heapCollapses / 100) << st.heapCollapses << " heap collapses";
  }
}

// Placements off the lattice (the quadric's optimum) land micrometres
// beside pixel edges at walls; where such an edge is a cut line
// (cutLines), the vertex goes onto it instead, within the bound.
TEST(SimplifyTile, PlacementsBesideACutLineLandOnIt) {
  const HeightGrid g = test::townWindow(256, 0.0);
  const GridFrame f = GridFrame::of(g);
  const double snap = SimplifyOptions::kCutLineSnapPixels * f.dx;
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
  for (double e : {edges.front(), edges.back()}) {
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
    EXPECT_GT(on, 0);
  }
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
  gio.stepTolerance = greedy.greedyStepFactor * 0.5;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &bulk, gio));
  EXPECT_TRUE(out == bulk);
  // At a bound of a few centimetres the step tolerance stays at its floor
  // (greedyStepMinimum), not 4 x bound.
  greedy.maxError = gio.bound = 0.05;
  const TileMesh fine = simplifyGrid(g, greedy);
  gio.stepTolerance = greedy.greedyStepMinimum;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &bulk, gio));
  EXPECT_TRUE(fine == bulk);
  gio.stepTolerance = greedy.greedyStepFactor * 0.05;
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

TEST(SimplifyTile, Deterministic) {
  const HeightGrid g = randomScene(3, 70, 60, 0.03);
  const TileMesh in = buildGridMesh(g);
  EXPECT_TRUE(simplifyTile(g, in, errorMode(0.2)) == simplifyTile(g, in, errorMode(0.2)));
}

TEST(SimplifyTile, ColourEdgeOnFlatGroundSurvives) {
  // Flat ground, a red square on grey: with colour the outline keeps
  // vertices, without colour everything collapses to two triangles.
  HeightGrid g = makeGrid(24, 24, 0.2, [](int, int) { return 10.0f; });
  g.colors.resize(g.z.size());
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i)
      g.colors[g.index(i, j)] = (i >= 8 && i < 16 && j >= 8 && j < 16) ? Rgb{0.9f, 0.1f, 0.1f} : Rgb{0.5f, 0.5f, 0.5f};
  const TileMesh in = buildGridMesh(g);
  SimplifyOptions o;
  o.ratio = 0.05;  // 46 of 1058 triangles
  const TileMesh withColour = simplifyTile(g, in, o);
  expectTileInvariants(in, withColour, g);
  // Vertices within one pixel of the red square's outline (pixel centres
  // 7.5 .. 15.5 in grid units) mark the colour edge the metric keeps.
  auto nearOutline = [&](const TileMesh& m) {
    int n = 0;
    for (const Vec3& p : m.positions) {
      const double i = p.x / 0.2 - 0.5, j = (24 * 0.2 - p.y) / 0.2 - 0.5;
      const bool insideBand = i > 6.5 && i < 16.5 && j > 6.5 && j < 16.5;
      const bool core = i > 8.5 && i < 14.5 && j > 8.5 && j < 14.5;
      n += insideBand && !core;
    }
    return n;
  };
  EXPECT_GE(nearOutline(withColour), 4) << "the red square's outline should keep vertices";
  o.colorWeight = 0;
  const TileMesh noColour = simplifyTile(g, in, errorMode(0.01));
  EXPECT_EQ(noColour.triangles.size(), 2u);
}

// The least-squares height refit: the same triangles and the same x, y of
// every vertex as without it, the heights of border and locked vertices
// unchanged, and a lower (never higher) RMSE; in error mode the bound still
// holds. Random scenes with and without holes, and the real DSMs where
// present. `ratio` leaves free vertices to refit (the random holes' outlines
// alone take more than 1 % of the grid's triangles).
void expectRefitOnlyLowersRmse(const HeightGrid& g, const std::string& name, double ratioTarget = 0.01) {
  const TileMesh in = buildGridMesh(g);
  for (bool ratio : {true, false}) {
    SCOPED_TRACE(name + (ratio ? ", ratio " + std::to_string(ratioTarget) : ", max-error 0.2"));
    SimplifyOptions with;
    if (ratio) with.ratio = ratioTarget;
    else with.maxError = 0.2;
    SimplifyOptions without = with;
    without.ratioRefitPasses = 0;
    without.errorRefitPasses = 0;
    const TileMesh a = simplifyTile(g, in, with), b = simplifyTile(g, in, without);
    expectTileInvariants(in, a, g);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_TRUE(a.triangles == b.triangles);
    const double xw = g.xs.front(), xe = g.xs.back(), yn = g.ys.front(), ys = g.ys.back();
    int moved = 0;
    for (std::size_t v = 0; v < a.positions.size(); ++v) {
      const Vec3 &p = a.positions[v], &q = b.positions[v];
      EXPECT_EQ(p.x, q.x);
      EXPECT_EQ(p.y, q.y);
      if (p.x == xw || p.x == xe || p.y == yn || p.y == ys) EXPECT_EQ(p.z, q.z) << "a border vertex moved";
      moved += p.z != q.z;
    }
    EXPECT_GT(moved, 0);
    const double ra = measureVerticalError(a, g, windowRect(g)).rmse, rb = measureVerticalError(b, g, windowRect(g)).rmse;
    EXPECT_LE(ra, rb * 1.001) << "refit raised the RMSE";
    EXPECT_LT(ra, rb) << "refit changed nothing measurable";
    if (!ratio) EXPECT_LE(measureVerticalError(a, g, windowRect(g)).max, 0.2);
  }
}

TEST(SimplifyTile, HeightRefitOnlyLowersRmse) {
  for (uint32_t seed = 1; seed <= 3; ++seed)
    for (bool holes : {false, true})
      expectRefitOnlyLowersRmse(test::scene(seed, 150 + 20 * seed, 140, holes),
                                "seed " + std::to_string(seed) + (holes ? " holes" : ""), holes ? 0.05 : 0.01);
}

TEST(SimplifyTile, HeightRefitOnlyLowersRmseOnRealDsms) {
  LANDMESH_REQUIRE_SHARED(bresse, "ign-bresse-village/dsm_050cm_filled.tif");
  LANDMESH_REQUIRE_SHARED(montpellier, "ign-montpellier-centre/dsm_050cm_holes.tif");
  for (const std::string& dsm : {bresse, montpellier}) {
    HeightGrid g;
    ASSERT_TRUE(test::readDsm(dsm, "", &g));
    expectRefitOnlyLowersRmse(g, dsm);
  }
}

// Hole outlines take part in the refit (their heights only: the holes and
// the footprint stay), and with refitBorderHeights (the pipeline's leaf
// tiles) so does the window border; each lowers the RMSE further and the
// error bound still holds.
TEST(SimplifyTile, HeightRefitMovesHoleOutlinesAndOnRequestTheBorder) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const HeightGrid g = test::scene(seed, 160, 150, true);
    const TileMesh in = buildGridMesh(g);
    const double xw = g.xs.front(), xe = g.xs.back(), yn = g.ys.front(), ys = g.ys.back();
    auto onBorder = [&](const Vec3& p) { return p.x == xw || p.x == xe || p.y == yn || p.y == ys; };
    for (bool ratio : {true, false}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + (ratio ? " ratio" : " max-error"));
      SimplifyOptions none;
      if (ratio) none.ratio = 0.05;
      else none.maxError = 0.2;
      none.ratioRefitPasses = 0;
      none.errorRefitPasses = 0;
      SimplifyOptions inner = none, all = none;
      inner.ratioRefitPasses = all.ratioRefitPasses = 2;
      inner.errorRefitPasses = all.errorRefitPasses = 1;
      all.refitBorderHeights = true;
      const TileMesh a = simplifyTile(g, in, none), b = simplifyTile(g, in, inner), c = simplifyTile(g, in, all);
      expectTileInvariants(in, c, g);
      ASSERT_TRUE(a.triangles == b.triangles && a.triangles == c.triangles);
      // Boundary vertices: on an edge of one triangle only.
      std::map<std::pair<uint32_t, uint32_t>, int> edgeUses;
      for (const Tri& t : a.triangles)
        for (int k = 0; k < 3; ++k) ++edgeUses[std::minmax(t.v[k], t.v[(k + 1) % 3])];
      std::vector<char> boundary(a.positions.size(), 0);
      for (const auto& [e, uses] : edgeUses)
        if (uses == 1) boundary[e.first] = boundary[e.second] = 1;
      int outlineMoved = 0, borderMovedInner = 0, borderMovedAll = 0;
      for (std::size_t v = 0; v < a.positions.size(); ++v) {
        EXPECT_EQ(a.positions[v].x, c.positions[v].x);
        EXPECT_EQ(a.positions[v].y, c.positions[v].y);
        if (!boundary[v]) continue;
        if (onBorder(a.positions[v])) {
          borderMovedInner += b.positions[v].z != a.positions[v].z;
          borderMovedAll += c.positions[v].z != a.positions[v].z;
        } else {
          outlineMoved += b.positions[v].z != a.positions[v].z;
        }
      }
      EXPECT_GT(outlineMoved, 0) << "no hole-outline vertex was refit";
      EXPECT_EQ(borderMovedInner, 0) << "a window-border vertex moved without refitBorderHeights";
      EXPECT_GT(borderMovedAll, 0) << "refitBorderHeights moved no window-border vertex";
      const Rect w = windowRect(g);
      const double ra = measureVerticalError(a, g, w).rmse, rb = measureVerticalError(b, g, w).rmse,
                   rc = measureVerticalError(c, g, w).rmse;
      EXPECT_LT(rb, ra);
      EXPECT_LE(rc, rb * 1.001);
      if (!ratio) EXPECT_LE(measureVerticalError(c, g, w).max, 0.2);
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
  std::vector<std::pair<std::string, SimplifyOptions>> options(7);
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
  for (const auto& [gname, g] : grids)
    for (const auto& [oname, o] : options) {
      if (o.method == SimplifyMethod::kPlainHeap && g.width > 40) continue;  // slow, and the same path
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

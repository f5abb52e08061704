#include "landmesh/simplify/greedy_insertion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "simplify/simplify_test_support.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

using test::expectConforming;
using test::expectTileInvariants;
using test::makeGrid;
using test::scene;
using test::windowRect;

// Every property greedyInsertionMesh promises, on one window and bound,
// with plain Delaunay flips and with the height-step rules at a tolerance of
// 4 x bound (the simplifier's) and, unless `extremes` is false, of 0 (every
// flip decided by the step rules where they apply: the most flips across
// steps).
void expectGreedyResult(const HeightGrid& g, double bound, double stepTolerance, int startBlock = 0);
void expectGreedyResult(const HeightGrid& g, double bound, bool extremes = true) {
  for (double step : {std::numeric_limits<double>::infinity(), 4 * bound, 0.0}) {
    if (step == 0.0 && !extremes) continue;
    SCOPED_TRACE("step tolerance " + std::to_string(step));
    expectGreedyResult(g, bound, step);
  }
}
void expectGreedyResult(const HeightGrid& g, double bound, double stepTolerance, int startBlock) {
  const TileMesh in = buildGridMesh(g);
  GreedyInsertionOptions o;
  o.bound = bound;
  o.stepTolerance = stepTolerance;
  o.startBlock = startBlock;
  TileMesh out;
  std::vector<uint32_t> kept;
  GreedyInsertionStats st;
  ASSERT_TRUE(greedyInsertionMesh(g, in, &out, o, &st, &kept));
  expectTileInvariants(in, out, g);
  expectConforming(in, out, g);
  const VerticalError e = measureVerticalError(out, g, windowRect(g));
  EXPECT_LE(e.max, bound);
  EXPECT_LE(st.maxError, bound);
  EXPECT_EQ(e.samples, measureVerticalError(in, g, windowRect(g)).samples) << "covered pixels changed";
  ASSERT_EQ(kept.size(), out.positions.size());
  for (std::size_t v = 0; v < kept.size(); ++v) {
    EXPECT_TRUE(in.positions[kept[v]] == out.positions[v]);
    if (v > 0) EXPECT_LT(kept[v - 1], kept[v]) << "vertices not in grid order";
  }
  TileMesh again;
  ASSERT_TRUE(greedyInsertionMesh(g, in, &again, o));
  EXPECT_TRUE(again == out) << "not deterministic";
}

TEST(GreedyInsertion, RandomScenesKeepEveryInvariantAndTheBound) {
  for (uint32_t seed = 1; seed <= 5; ++seed)
    for (bool holes : {false, true})
      for (double bound : {0.02, 0.3, 2.0}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " holes " + std::to_string(holes) + " bound " +
                     std::to_string(bound));
        // (Tolerance 0 on the two smaller scenes: its flips cascade and cost.)
        expectGreedyResult(scene(seed, 40 + 23 * seed, 35 + 17 * seed, holes), bound, /*extremes=*/seed <= 2);
      }
}

// Heights that are exactly representable and collinear in many ways (steps,
// ridges on block diagonals, constant areas): worst pixels land on edges,
// which must be split, never turned into slivers.
TEST(GreedyInsertion, LatticeAlignedFeaturesSplitEdges) {
  std::mt19937 rng(7);
  for (int k = 0; k < 12; ++k) {
    const int w = 9 + int(rng() % 40), h = 9 + int(rng() % 40);
    const int kind = k % 4;
    HeightGrid g = makeGrid(w, h, 0.5, [&](int i, int j) {
      switch (kind) {
        case 0: return float(i == j || i + j == w - 1 ? 3 : 0);         // diagonal ridges
        case 1: return float((i / 4 + j / 4) % 2 ? 2 : 0);              // checkerboard of steps
        case 2: return float(i % 8 == 0 || j % 8 == 0 ? 1 : 0);         // lattice lines
        default: return (rng() % 5 == 0) ? NAN : float(rng() % 3);      // noise with holes
      }
    });
    SCOPED_TRACE("case " + std::to_string(k));
    expectGreedyResult(g, 0.01);
  }
}

TEST(GreedyInsertion, PlaneIsTwoTrianglesAndASpikeIsKept) {
  // 65 x 65 pixels = one 64-cell block.
  HeightGrid g = makeGrid(65, 65, 0.2, [](int i, int j) { return float(3 + 0.1 * i - 0.05 * j); });
  TileMesh out;
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, GreedyInsertionOptions{0.01}));
  EXPECT_EQ(out.triangles.size(), 2u);
  // The block's centre lies on its diagonal: the spike splits that edge
  // (four triangles around it), then the pyramid's faces get refined.
  g.z[g.index(32, 32)] += 5;
  GreedyInsertionOptions one;
  one.bound = 0.5;
  one.maxTriangles = 3;
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, one));
  EXPECT_EQ(out.triangles.size(), 4u);
  bool found = false;
  for (const Vec3& p : out.positions) found |= p.x == g.xs[32] && p.y == g.ys[32];
  EXPECT_TRUE(found);
  expectGreedyResult(g, 0.5);
  // Off the diagonal: a split into three, then Delaunay flips.
  g = makeGrid(65, 65, 0.2, [](int i, int j) { return float(i == 20 && j == 50 ? 9 : 0); });
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, GreedyInsertionOptions{0.5}));
  EXPECT_LE(measureVerticalError(out, g, windowRect(g)).max, 0.5);
  expectTileInvariants(buildGridMesh(g), out, g);
}

// Large triangles are scanned on every fourth row and column first: a spike
// on pixels off that sub-lattice, alone on flat or gently waving ground (the
// sub-lattice then finds errors just under the bound), is still found by
// the full scan and becomes a vertex; the bound holds everywhere.
TEST(GreedyInsertion, SpikesOffTheSampledLatticeAreFound) {
  const int spikes[][2] = {{101, 203}, {7, 298}, {298, 1}, {150, 150}, {33, 61}};
  for (double wave : {0.0, 0.45}) {
    HeightGrid g = makeGrid(300, 300, 0.2, [&](int i, int j) {
      return float(wave * std::sin(0.05 * i) * std::cos(0.04 * j));
    });
    for (const auto& s : spikes) g.z[g.index(s[0], s[1])] += 4.0f;
    SCOPED_TRACE("wave " + std::to_string(wave));
    TileMesh out;
    ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, GreedyInsertionOptions{0.5}));
    for (const auto& s : spikes) {
      bool vertex = false;
      for (const Vec3& p : out.positions) vertex |= p.x == g.xs[s[0]] && p.y == g.ys[s[1]];
      EXPECT_TRUE(vertex) << s[0] << ", " << s[1];
    }
    expectGreedyResult(g, 0.5, /*extremes=*/false);
  }
}

// Not a power of two plus one: without nodata the start is still the two
// triangles over the corners (no strips of small blocks along the borders),
// so a plane stays two triangles; nodata brings the RTIN start back.
TEST(GreedyInsertion, WindowsWithoutNodataStartFromTwoTriangles) {
  HeightGrid g = makeGrid(100, 37, 0.2, [](int i, int j) { return float(1 - 0.02 * i + 0.07 * j); });
  TileMesh out;
  GreedyInsertionStats st;
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, GreedyInsertionOptions{0.001}, &st));
  EXPECT_EQ(st.startTriangles, 2);
  EXPECT_EQ(out.triangles.size(), 2u);
  expectGreedyResult(g, 0.001);
  g.z[g.index(40, 20)] = NAN;
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, GreedyInsertionOptions{0.001}, &st));
  EXPECT_GT(st.startTriangles, 2);
  expectGreedyResult(g, 0.001);
}

TEST(GreedyInsertion, StartBlocksKeepEveryInvariantAndTheBound) {
  for (uint32_t seed = 1; seed <= 3; ++seed)
    for (bool holes : {false, true})
      for (int block : {2, 8, 32}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " holes " + std::to_string(holes) + " block " +
                     std::to_string(block));
        expectGreedyResult(scene(seed, 50 + 23 * seed, 41 + 17 * seed, holes), 0.3, 1.2, block);
      }
  // A plane: one block's two triangles per block, the last ones clipped.
  const HeightGrid g = makeGrid(100, 37, 0.2, [](int i, int j) { return float(1 - 0.02 * i + 0.07 * j); });
  GreedyInsertionOptions o{0.001};
  o.startBlock = 32;
  TileMesh out;
  GreedyInsertionStats st;
  ASSERT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, o, &st));
  EXPECT_EQ(st.startTriangles, 2 * 4 * 2);
  EXPECT_EQ(st.insertions, 0);
}

// The point of a start block: a change of the heights in one place leaves
// the vertices of the mesh a few blocks away as they were (from two
// triangles over the corners, the first insertions span the whole window
// and every later one depends on them).
TEST(GreedyInsertion, StartBlocksKeepAChangeLocal) {
  for (bool holes : {false, true}) {
    SCOPED_TRACE(holes ? "with holes" : "without holes");
    const HeightGrid before = scene(11, 257, 233, holes);
    HeightGrid after = before;
    for (int j = 40; j < 70; ++j)
      for (int i = 50; i < 80; ++i)
        if (!std::isnan(after.z[after.index(i, j)])) after.z[after.index(i, j)] += 4.0f;
    GreedyInsertionOptions o{0.3};
    o.stepTolerance = 1.2;
    o.startBlock = 32;
    auto farVertices = [&](const HeightGrid& g) {
      TileMesh out;
      std::vector<uint32_t> kept;
      EXPECT_TRUE(greedyInsertionMesh(g, buildGridMesh(g), &out, o, nullptr, &kept));
      std::vector<Vec3> far;
      for (const Vec3& p : out.positions)
        if (p.x > g.xs[150] || p.y < g.ys[150]) far.push_back(p);
      return far;
    };
    const std::vector<Vec3> a = farVertices(before), b = farVertices(after);
    ASSERT_GT(a.size(), 100u);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k] == b[k]) << k;
  }
}

TEST(GreedyInsertion, TriangleBudgets) {
  const HeightGrid g = scene(3, 129, 129, false);  // one 128-cell block: two triangles to start
  const TileMesh in = buildGridMesh(g);
  GreedyInsertionOptions o;
  o.bound = 0.001;
  o.maxTriangles = 300;
  TileMesh out;
  ASSERT_TRUE(greedyInsertionMesh(g, in, &out, o));
  EXPECT_GE(out.triangles.size(), 300u);
  EXPECT_LE(out.triangles.size(), 303u);
  expectTileInvariants(in, out, g);
  // minTriangles: past the bound until the budget is there.
  o.bound = 100;
  o.maxTriangles = 0;
  o.minTriangles = 500;
  ASSERT_TRUE(greedyInsertionMesh(g, in, &out, o));
  EXPECT_GE(out.triangles.size(), 500u);
  EXPECT_LE(out.triangles.size(), 503u);
}

TEST(GreedyInsertion, RefusesUnevenSpacingAndForeignMeshes) {
  HeightGrid g = makeGrid(30, 30, 0.2, [](int i, int) { return float(i); });
  TileMesh in = buildGridMesh(g);
  TileMesh out;
  HeightGrid uneven = g;
  uneven.xs.back() -= 0.05;  // a clipped last block
  EXPECT_FALSE(greedyInsertionMesh(uneven, buildGridMesh(uneven), &out, GreedyInsertionOptions{}));
  in.positions[3].z += 1;
  EXPECT_FALSE(greedyInsertionMesh(g, in, &out, GreedyInsertionOptions{}));
  const HeightGrid tiny = makeGrid(2, 9, 0.2, [](int, int) { return 1.0f; });
  EXPECT_FALSE(greedyInsertionMesh(tiny, buildGridMesh(tiny), &out, GreedyInsertionOptions{}));
}

// Flat-roofed blocks 12 m above the ground, with walls along the lattice
// and across it: the Delaunay triangles cross the walls and need a vertex
// every few pixels along them, the step rules keep the diagonals that run
// along a wall (the same bound, far fewer vertices).
TEST(GreedyInsertion, HeightStepsKeepTheDiagonalsAlongWalls) {
  const HeightGrid g = makeGrid(160, 140, 0.2, [](int i, int j) {
    const bool block = (i >= 20 && i < 70 && j >= 15 && j < 60) ||      // along the lattice
                       (i + j >= 150 && i + j < 230 && i - j >= -10 && i - j < 50);  // at 45 degrees
    const bool slanted = i >= 90 && i < 150 && j >= 80 && j < 130 && 2 * i - j < 200;  // a 1:2 wall
    return float(block || slanted ? 12.0 + 0.01 * i : 0.02 * j);
  });
  GreedyInsertionOptions delaunay, steps;
  delaunay.bound = steps.bound = 0.5;
  steps.stepTolerance = 4 * steps.bound;
  TileMesh plain, stepped;
  GreedyInsertionStats plainStats, stepStats;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &plain, delaunay, &plainStats));
  ASSERT_TRUE(greedyInsertionFromGrid(g, &stepped, steps, &stepStats));
  EXPECT_EQ(plainStats.stepFlips + plainStats.refusedFlips, 0);
  EXPECT_GT(stepStats.stepFlips, 0);
  EXPECT_GT(stepStats.refusedFlips, 0);
  EXPECT_LE(measureVerticalError(stepped, g, windowRect(g)).max, 0.5);
  EXPECT_LT(double(stepped.positions.size()), 0.7 * double(plain.positions.size()))
      << stepped.positions.size() << " vertices with the step rules, " << plain.positions.size() << " without";
  expectGreedyResult(g, 0.5);
}

TEST(GreedyInsertion, RealDsmTiles) {
  int ran = 0;
  for (const char* dir : {"ign-bresse-village", "ign-montpellier-centre"}) {
    const std::string dsm = test::sharedData(std::string(dir) + "/dsm_050cm_holes.tif");
    if (dsm.empty()) continue;
    HeightGrid g;
    ASSERT_TRUE(test::readDsm(dsm, "", &g));
    for (double bound : {0.1, 0.5, 3.0}) {
      SCOPED_TRACE(std::string(dir) + " bound " + std::to_string(bound));
      expectGreedyResult(g, bound, /*extremes=*/false);  // (tolerance 0: the random and lattice scenes)
    }
    ++ran;
  }
  if (ran == 0) GTEST_SKIP() << "../shared/data is absent (a user's clone has none): real DSM tiles not tested";
}

}  // namespace
}  // namespace landmesh

#include "landmesh/stitch/stitch_seam.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "stitch/seam_test_support.hpp"

namespace landmesh {
namespace {

// A strip on one side of the vertical line x = 0: line points (0, ys[i],
// zs[i]) and two parallel columns at x = -1, -2 (west side) or +1, +2 (east
// side), so that line points other than the first and last two have an
// interior fan (only such points may slide, see SeamPoint).
TileMesh strip(const std::vector<double>& ys, const std::vector<double>& zs, bool west) {
  TileMesh m;
  const double dir = west ? -1.0 : 1.0;
  for (std::size_t i = 0; i < ys.size(); ++i)
    for (int k = 0; k < 3; ++k) m.positions.push_back({dir * k, ys[i], k == 0 ? zs[i] : 0.0});  // 3i + k
  for (uint32_t i = 0; i + 1 < ys.size(); ++i)
    for (uint32_t k = 0; k < 2; ++k) {
      // Cell between columns k, k+1 and rows i, i+1 (column k nearer the line).
      const uint32_t p = 3 * i + k, q = 3 * i + k + 1, pn = p + 3, qn = q + 3;
      if (west) {
        m.triangles.push_back({{q, p, pn}});
        m.triangles.push_back({{q, pn, qn}});
      } else {
        m.triangles.push_back({{p, q, qn}});
        m.triangles.push_back({{p, qn, pn}});
      }
    }
  return m;
}

std::vector<Vec3> positionsOf(const std::vector<SeamPoint>& side) {
  std::vector<Vec3> out;
  for (const SeamPoint& p : side) out.push_back(p.position);
  return out;
}

const SeamLine kLine{true, 0.0};

TEST(StitchSeam, IdenticalSidesMergeToThemselvesAndApplyIsANoOp) {
  const std::vector<double> ys{0, 0.7, 1.3, 2}, zs{1, 2.5, 3, 0.5};
  TileMesh west = strip(ys, zs, true), east = strip(ys, zs, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  ASSERT_EQ(ref.size(), 4u);
  for (std::size_t i = 0; i + 1 < ref.size(); ++i) EXPECT_TRUE(ref[i].connectedToNext);
  EXPECT_FALSE(ref.back().connectedToNext);
  const std::vector<Vec3> merged = mergeSeam(ref, mov, {});
  EXPECT_EQ(merged, positionsOf(ref));
  const TileMesh west0 = west, east0 = east;
  applySeam(west, kLine, merged);
  applySeam(east, kLine, merged);
  EXPECT_EQ(west, west0);
  EXPECT_EQ(east, east0);
}

TEST(StitchSeam, PointWithinEpsilonSnapsToTheReferencePoint) {
  TileMesh west = strip({0, 1, 2, 3}, {1, 5, 2, 0}, true), east = strip({0, 1.03, 2, 3}, {1, 4, 2, 0}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  ASSERT_LT(mov[1].slideMin, 1.0);  // may slide down to 1.0
  ASSERT_GT(mov[1].slideMax, 1.03);
  const std::vector<Vec3> merged = mergeSeam(ref, mov, StitchOptions{0.05});
  EXPECT_EQ(merged, positionsOf(ref));
  const TileMesh west0 = west;
  applySeam(west, kLine, merged);
  applySeam(east, kLine, merged);
  EXPECT_EQ(west, west0);
  EXPECT_EQ(east.positions.size(), 12u);  // moved, nothing inserted
  EXPECT_EQ(east.triangles.size(), 12u);
  EXPECT_EQ(east.positions[3], (Vec3{0, 1, 5}));
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), merged);
  EXPECT_EQ(test::countFlipped(east), 0);
}

TEST(StitchSeam, PointFartherThanEpsilonSplitsTheReferenceEdge) {
  TileMesh west = strip({0, 1, 2}, {1, 5, 2}, true), east = strip({0, 1.3, 2}, {1, 4, 2}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  const std::vector<Vec3> merged = mergeSeam(ref, mov, StitchOptions{0.05});
  // The moved point keeps its place and takes the reference edge's height.
  const double z = 5.0 + (1.3 - 1.0) / (2.0 - 1.0) * (2.0 - 5.0);
  const std::vector<Vec3> expected{{0, 0, 1}, {0, 1, 5}, {0, 1.3, z}, {0, 2, 2}};
  EXPECT_EQ(merged, expected);
  applySeam(west, kLine, merged);
  applySeam(east, kLine, merged);
  EXPECT_EQ(west.triangles.size(), 9u);  // one split
  EXPECT_EQ(east.triangles.size(), 9u);  // the reverse pass: (0, 1) inserted
  EXPECT_EQ(positionsOf(extractSeamSide(west, kLine)), expected);
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), expected);
  EXPECT_EQ(test::countFlipped(west), 0);
  EXPECT_EQ(test::countFlipped(east), 0);
}

TEST(StitchSeam, EndPointsNeverMove) {
  // The moved side's first point is 1 cm from the reference's: as a run end
  // it stays where it is (and takes the reference height there).
  TileMesh west = strip({0, 1, 2}, {1, 5, 2}, true), east = strip({0.01, 1, 2}, {7, 4, 2}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  EXPECT_EQ(mov[0].slideMin, mov[0].slideMax);
  EXPECT_EQ(mov[2].slideMin, mov[2].slideMax);
  const std::vector<Vec3> merged = mergeSeam(ref, mov, StitchOptions{0.05});
  const std::vector<Vec3> expected{{0, 0, 1}, {0, 0.01, 1 + 0.01 * 4}, {0, 1, 5}, {0, 2, 2}};
  ASSERT_EQ(merged.size(), 4u);
  EXPECT_EQ(merged[0], expected[0]);
  EXPECT_EQ(merged[1].y, 0.01);
  EXPECT_DOUBLE_EQ(merged[1].z, expected[1].z);
  EXPECT_EQ(merged[2], expected[2]);
  EXPECT_EQ(merged[3], expected[3]);
  applySeam(east, kLine, merged);
  const auto after = positionsOf(extractSeamSide(east, kLine));
  // (0, 0) lies in the east side's gap (below its first point): ignored.
  EXPECT_EQ(after, std::vector<Vec3>(merged.begin() + 1, merged.end()));
}

TEST(StitchSeam, ReferenceEndAttractsTheNearestPointBeyondEpsilon) {
  // Figure 5's corner case: the moved interior point 1.8 is 0.2 m from the
  // reference run's end 2: it is stitched to it.
  TileMesh west = strip({0, 1, 2}, {1, 5, 2}, true), east = strip({-1, 1.8, 3, 4}, {0, 4, 0, 0}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  ASSERT_GT(mov[1].slideMax, 2.0);
  const std::vector<Vec3> merged = mergeSeam(ref, mov, StitchOptions{0.05});
  const std::vector<Vec3> expected{{0, -1, 0}, {0, 0, 1}, {0, 1, 5}, {0, 2, 2}, {0, 3, 0}, {0, 4, 0}};
  EXPECT_EQ(merged, expected);
  applySeam(east, kLine, merged);
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), expected);
  EXPECT_EQ(test::countFlipped(east), 0);
}

// The east side of x = 0 on [0, 2] x [-1, 3] whose line point B = (0, 1.04)
// has the interior fan F = f, G = (1, 1.02), D = (1, 0), E = (1, 2).
TileMesh fanMesh(double fx, double fy) {
  TileMesh m;
  m.positions = {{0, -1, 0}, {0, 0, 0},  {0, 1.04, 0}, {0, 2, 0}, {0, 3, 0},  {fx, fy, 0}, {1, 1.02, 0},
                 {1, 0, 0},  {1, 2, 0},  {1, -1, 0},   {2, -1, 0}, {2, 1.02, 0}, {2, 3, 0}, {1, 3, 0}};
  enum : uint32_t { L0, A, B, C, L4, F, G, D, E, P9, P10, P11, P12, P13 };
  m.triangles = {{{L0, P9, D}},  {{L0, D, A}},    {{P9, P10, D}}, {{D, P10, P11}}, {{D, P11, G}}, {{G, P11, P12}},
                 {{G, P12, E}},  {{E, P12, P13}}, {{A, D, G}},    {{A, G, F}},     {{A, F, B}},   {{B, F, G}},
                 {{B, G, E}},    {{B, E, C}},     {{C, E, P13}},  {{C, P13, L4}}};
  return m;
}

TEST(StitchSeam, SnapThatWouldFlipAThinTriangleBecomesASplit) {
  TileMesh west = strip({-1, 0, 1, 2, 3}, {0, 0, 0, 0, 0}, true);
  const auto ref = extractSeamSide(west, kLine);
  // Control: with F far from B, B (4 cm from the reference point 1) snaps.
  {
    TileMesh east = fanMesh(0.3, 0.5);
    ASSERT_EQ(test::countFlipped(east), 0);
    const auto mov = extractSeamSide(east, kLine);
    ASSERT_EQ(mov.size(), 5u);
    EXPECT_LE(mov[2].slideMin, 1.0);
    const auto merged = mergeSeam(ref, mov, StitchOptions{0.05});
    EXPECT_EQ(merged, positionsOf(ref));
    applySeam(east, kLine, merged);
    EXPECT_EQ(test::countFlipped(east), 0);
    EXPECT_EQ(east.positions[2], (Vec3{0, 1, 0}));
  }
  // F just below B: moving B to 1.0 would flip triangle (B, F, G).
  TileMesh east = fanMesh(0.01, 1.02);
  ASSERT_EQ(test::countFlipped(east), 0);
  const auto mov = extractSeamSide(east, kLine);
  EXPECT_GT(mov[2].slideMin, 1.02);
  EXPECT_LT(mov[2].slideMin, 1.04);
  const auto merged = mergeSeam(ref, mov, StitchOptions{0.05});
  ASSERT_EQ(merged.size(), 6u);
  EXPECT_EQ(merged[3], (Vec3{0, 1.04, 0}));
  applySeam(east, kLine, merged);
  EXPECT_EQ(test::countFlipped(east), 0);
  EXPECT_EQ(east.positions[2].y, 1.04);
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), merged);
  // Moving B by hand instead would flip: the guard is real.
  TileMesh forced = fanMesh(0.01, 1.02);
  forced.positions[2].y = 1.0;
  EXPECT_GT(test::countFlipped(forced), 0);
}

TEST(StitchSeam, OnlyOverlappingRunsAreStitched) {
  // Reference: runs [0, 1] and [3, 4] (nodata between); moved: one run [0, 4].
  TileMesh west = strip({0, 1}, {1, 1}, true);
  TileMesh w2 = strip({3, 4}, {2, 2}, true);
  for (Tri t : w2.triangles) {
    for (uint32_t& v : t.v) v += static_cast<uint32_t>(west.positions.size());
    west.triangles.push_back(t);
  }
  west.positions.insert(west.positions.end(), w2.positions.begin(), w2.positions.end());
  TileMesh east = strip({0, 2, 4}, {1, 9, 2}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  ASSERT_EQ(ref.size(), 4u);
  EXPECT_TRUE(ref[0].connectedToNext);
  EXPECT_FALSE(ref[1].connectedToNext);
  const auto merged = mergeSeam(ref, mov, StitchOptions{0.05});
  // The moved point at 2 lies in the reference's gap: it keeps its height.
  const std::vector<Vec3> expected{{0, 0, 1}, {0, 1, 1}, {0, 2, 9}, {0, 3, 2}, {0, 4, 2}};
  EXPECT_EQ(merged, expected);
  const TileMesh west0 = west;
  applySeam(west, kLine, merged);
  EXPECT_EQ(west, west0);  // nothing of the seam falls inside its runs
  applySeam(east, kLine, merged);
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), expected);
  EXPECT_EQ(test::countFlipped(east), 0);
}

TEST(StitchSeam, RunEndsARoundingErrorApartAreOnePoint) {
  // Where a hole meets the cut line both tiles end their run where the same
  // outline edge crosses it, computed from that edge's own end points in
  // each tile: the two crossings can differ in the last bits. They are one
  // point (run ends never slide, so a rounding difference must not make two
  // seam points a nanometre apart).
  const double a = 1.0, b = std::nextafter(std::nextafter(1.0, 2.0), 2.0);
  TileMesh west = strip({a, 2, 3}, {1, 1, 1}, true);
  TileMesh east = strip({b, 2, 3}, {1, 1, 1}, false);
  const auto ref = extractSeamSide(west, kLine), mov = extractSeamSide(east, kLine);
  const auto merged = mergeSeam(ref, mov, StitchOptions{0.05});
  EXPECT_EQ(merged, positionsOf(ref));
  applySeam(east, kLine, merged);
  EXPECT_EQ(positionsOf(extractSeamSide(east, kLine)), positionsOf(ref));
  EXPECT_EQ(test::countFlipped(east), 0);
}

TEST(StitchSeam, ApplyInterpolatesColoursOfInsertedPoints) {
  TileMesh east = strip({0, 2}, {0, 0}, false);
  east.colors.assign(east.positions.size(), Rgb{});
  east.colors[0] = {0, 0, 0};
  east.colors[3] = {1, 1, 1};  // the line point (0, 2)
  applySeam(east, kLine, {{0, 0, 0}, {0, 0.5, 3}, {0, 2, 0}});
  ASSERT_EQ(east.colors.size(), east.positions.size());
  EXPECT_EQ(east.positions.back(), (Vec3{0, 0.5, 3}));
  EXPECT_FLOAT_EQ(east.colors.back().r, 0.25f);
}

// --- seam ends -------------------------------------------------------------

TEST(SeamEnds, PinnedHeightIsTheGridInterpolation) {
  // 4 x 4 window of 1 m pixels, z = 10 c + r (exactly bilinear).
  HeightGrid g;
  g.width = g.height = 4;
  for (int c = 0; c < 4; ++c) g.xs.push_back(c + 0.5);
  for (int r = 0; r < 4; ++r) g.ys.push_back(3.5 - r);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g.z.push_back(static_cast<float>(10 * c + r * r));
  TileMesh m = buildGridMesh(g);
  const Rect core{2.0, 2.0, 4.0, 4.0};  // cut west (x = 2) and south (y = 2)
  const CutSides sides{true, false, false, true};
  m = cutToCore(m, core, sides);
  pinSeamEnds(m, g, core, sides);
  int found = 0;
  for (const Vec3& p : m.positions) {
    if (p.x == 2.0 && p.y == 2.0) {  // core corner: rows 1, 2 (r^2 = 1, 4), columns 1, 2
      EXPECT_DOUBLE_EQ(p.z, 0.25 * (10 + 1) + 0.25 * (20 + 1) + 0.25 * (10 + 4) + 0.25 * (20 + 4));
      ++found;
    }
    if (p.x == 2.0 && p.y == 3.5) {  // west line meets the north hull row (row 0)
      EXPECT_DOUBLE_EQ(p.z, 15.0);
      ++found;
    }
    if (p.x == 3.5 && p.y == 2.0) {  // south line meets the east hull column (column 3)
      EXPECT_DOUBLE_EQ(p.z, 30.0 + 0.5 * 1 + 0.5 * 4);
      ++found;
    }
  }
  EXPECT_EQ(found, 3);
}

TEST(SeamEnds, NodataPixelsAreLeftOutOfTheInterpolation) {
  HeightGrid g;
  g.width = g.height = 4;
  for (int c = 0; c < 4; ++c) g.xs.push_back(c + 0.5);
  for (int r = 0; r < 4; ++r) g.ys.push_back(3.5 - r);
  g.z.assign(16, 1.0f);
  g.z[g.index(2, 1)] = 7.0f;
  g.z[g.index(1, 2)] = NAN;  // south-west of the corner (2, 2)
  TileMesh m;
  m.positions = {{2, 2, 0}, {3, 2, 0}, {2, 3, 0}};
  m.triangles = {{{0, 1, 2}}};
  pinSeamEnds(m, g, Rect{2, 2, 4, 4}, CutSides{true, false, false, true});
  EXPECT_DOUBLE_EQ(m.positions[0].z, (1.0 + 7.0 + 1.0) / 3.0);
  EXPECT_EQ(m.positions[1].z, 0.0);
}

// --- property tests over random layouts -------------------------------------

struct Layout {
  TilePlan plan;
  test::VirtualDsm dsm;
  StitchOptions options;
};

// Random tiling: 1 x N, N x 1 or N x M tiles, last tiles of 1-3 pixels half
// the time, mu in 1..4, unit or 0.5 m pixels, optional nodata blocks.
Layout randomLayout(unsigned seed, std::mt19937& rng) {
  std::uniform_int_distribution<int> pick(0, 1 << 20);
  Layout l;
  const int64_t Cs = 2 + pick(rng) % 7;
  const int64_t mu = 1 + pick(rng) % std::min<int64_t>(4, Cs / 2);
  const int shape = static_cast<int>(seed % 3);  // 0: 1 x N, 1: N x 1, 2: N x M
  const int64_t nw = shape == 0 ? 1 : 2 + pick(rng) % 3, nh = shape == 1 ? 1 : 2 + pick(rng) % 3;
  auto last = [&] { return pick(rng) % 2 ? 1 + pick(rng) % std::min<int64_t>(3, Cs) : 1 + pick(rng) % Cs; };
  int64_t Ws = Cs * (nw - 1) + last(), Hs = Cs * (nh - 1) + last();
  Ws = std::max<int64_t>(Ws, 2);
  Hs = std::max<int64_t>(Hs, 2);
  EXPECT_TRUE(makeTilePlan(Ws, Hs, TilingParams{Cs, mu, 1}, &l.plan).isOk());
  const double pixel = pick(rng) % 2 ? 1.0 : 0.5;
  l.dsm = test::makeVirtualDsm(Ws, Hs, pixel, pick(rng) % 3 == 0, rng);
  const double eps[4] = {0.0, 0.05, 0.3, 1.5};
  l.options.epsilon = eps[pick(rng) % 4] * pixel;
  return l;
}

std::vector<std::size_t> shuffled(std::size_t n, unsigned seed) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

double totalArea(const std::vector<TileMesh>& tiles) {
  double a = 0;
  for (const TileMesh& m : tiles)
    for (const Tri& t : m.triangles) a += 0.5 * orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]);
  return a;
}

// Checks the stitched tiles of a layout: watertight except next to nodata,
// no T-junction, manifold, no flip, every pixel cell covered once.
void expectSeamless(const Layout& l, const std::vector<TileMesh>& tiles, bool holesExact, const std::string& what) {
  const TileMesh welded = test::weld(tiles);
  EXPECT_EQ(test::countFlipped(welded), 0) << what;
  EXPECT_EQ(test::countNonManifold(welded), 0) << what;
  const auto cracks = test::crackEdges(welded, l.dsm);
  EXPECT_TRUE(cracks.empty()) << what << ": " << cracks.size() << " cracks, first " << cracks.front();
  EXPECT_EQ(test::countTJunctions(welded, test::cutLines(l.plan, l.dsm.frame())), 0) << what;
  EXPECT_EQ(test::coverageErrors(tiles, l.dsm, holesExact), 0) << what;
  if (holesExact) {
    int64_t cells = 0;
    for (int64_t r = 0; r + 1 < l.dsm.Hs; ++r)
      for (int64_t c = 0; c + 1 < l.dsm.Ws; ++c) cells += !l.dsm.cellTouchesNodata(c, r);
    const double expected = static_cast<double>(cells) * l.dsm.pixel * l.dsm.pixel;
    EXPECT_NEAR(totalArea(tiles), expected, 1e-9 * (1 + expected)) << what;
  }
}

TEST(StitchSeamProperty, RandomSubgridTilesStitchWatertightInAnyOrder) {
  int seams = 0, nonTrivial = 0;
  for (unsigned seed = 1; seed <= 400; ++seed) {
    std::mt19937 rng(seed);
    const Layout l = randomLayout(seed, rng);
    std::vector<TileMesh> meshes;
    for (int64_t i = 0; i < l.plan.tileCount(); ++i) {
      const double density = std::uniform_real_distribution<double>(0.15, 1.0)(rng);
      const double jitter = seed % 2 ? 0.45 : 0.0;
      meshes.push_back(test::randomSubgridMesh(l.dsm, l.plan.meshWindow(l.plan.keyOf(i)), density, rng, jitter));
    }
    const auto tiles = test::cutTiles(l.plan, l.dsm, meshes);
    const std::size_t pairs = test::seamPairs(l.plan).size();
    seams += static_cast<int>(pairs);
    const auto a = test::stitchTiles(l.plan, tiles, shuffled(pairs, seed), l.options);
    const auto b = test::stitchTiles(l.plan, tiles, shuffled(pairs, seed + 1000), l.options);
    EXPECT_EQ(a, b) << "seed " << seed << ": result depends on the merge order";
    for (std::size_t i = 0; i < a.size(); ++i) nonTrivial += !(a[i] == tiles[i].mesh);
    expectSeamless(l, a, true, "seed " + std::to_string(seed));
    if (testing::Test::HasFailure()) break;
  }
  EXPECT_GT(seams, 400);
  EXPECT_GT(nonTrivial, 400);  // seams really disagreed and were changed
}

TEST(StitchSeamProperty, WithoutStitchingTheChecksFindCracks) {
  // The checks of the property test are not vacuous: unstitched cut tiles
  // of disagreeing meshes have cracks or T-junctions.
  int found = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    std::mt19937 rng(seed);
    const Layout l = randomLayout(seed, rng);
    std::vector<TileMesh> meshes;
    for (int64_t i = 0; i < l.plan.tileCount(); ++i)
      meshes.push_back(test::randomSubgridMesh(l.dsm, l.plan.meshWindow(l.plan.keyOf(i)), 0.5, rng));
    std::vector<TileMesh> cut;
    for (auto& t : test::cutTiles(l.plan, l.dsm, meshes)) cut.push_back(std::move(t.mesh));
    const TileMesh welded = test::weld(cut);
    found += !test::crackEdges(welded, l.dsm).empty();
  }
  EXPECT_GT(found, 20);
}

TEST(StitchSeamProperty, SimplifiedTilesStitchWatertight) {
  for (unsigned seed = 1; seed <= 150; ++seed) {
    std::mt19937 rng(seed * 31 + 7);
    const Layout l = randomLayout(seed, rng);
    std::vector<TileMesh> meshes;
    SimplifyOptions so;
    so.maxError = 0.3;
    for (int64_t i = 0; i < l.plan.tileCount(); ++i) {
      const HeightGrid g = test::gridOf(l.dsm, l.plan.meshWindow(l.plan.keyOf(i)));
      meshes.push_back(simplifyTile(g, buildGridMesh(g), so));
    }
    const auto tiles = test::cutTiles(l.plan, l.dsm, meshes);
    const std::size_t pairs = test::seamPairs(l.plan).size();
    const auto a = test::stitchTiles(l.plan, tiles, shuffled(pairs, seed), l.options);
    const auto b = test::stitchTiles(l.plan, tiles, shuffled(pairs, seed + 7), l.options);
    EXPECT_EQ(a, b) << "seed " << seed;
    // The grid mesh keeps a triangle in cells with one nodata corner: those
    // cells may be covered or not, the rest exactly once.
    expectSeamless(l, a, false, "simplified, seed " + std::to_string(seed));
    if (testing::Test::HasFailure()) break;
  }
}

// Bilinear height of the DSM at (x, y) from the valid pixel centres around.
double dsmHeight(const test::VirtualDsm& d, double x, double y) {
  const RasterFrame f = d.frame();
  double sum = 0, w = 0;
  for (int64_t r = 0; r < d.Hs; ++r)
    for (int64_t c = 0; c < d.Ws; ++c) {
      const double wx = 1.0 - std::abs(f.columnX(c) - x) / d.pixel, wy = 1.0 - std::abs(f.rowY(r) - y) / d.pixel;
      if (wx <= 0 || wy <= 0 || !d.valid(c, r)) continue;
      sum += wx * wy * d.at(c, r);
      w += wx * wy;
    }
  return w > 0 ? sum / w : NAN;
}

TEST(SeamEnds, EveryTileAgreesOnTheGridHeightOfEverySeamEnd) {
  int checked = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    std::mt19937 rng(seed + 500);
    const Layout l = randomLayout(seed, rng);
    std::vector<TileMesh> meshes;
    for (int64_t i = 0; i < l.plan.tileCount(); ++i)
      meshes.push_back(test::randomSubgridMesh(l.dsm, l.plan.meshWindow(l.plan.keyOf(i)), 0.4, rng));
    const auto tiles = test::cutTiles(l.plan, l.dsm, meshes);
    const RasterFrame f = l.dsm.frame();
    // Seam ends: cut line crossings and cut line ends on the hull.
    std::vector<double> xs{f.columnX(0), f.columnX(l.dsm.Ws - 1)}, ys{f.rowY(0), f.rowY(l.dsm.Hs - 1)};
    std::vector<double> cutX, cutY;
    for (int64_t c = 1; c < l.plan.Nw; ++c) cutX.push_back(f.edgeX(c * l.plan.Cs));
    for (int64_t r = 1; r < l.plan.Nh; ++r) cutY.push_back(f.edgeY(r * l.plan.Cs));
    std::vector<std::pair<double, double>> ends;
    for (double x : cutX) {
      for (double y : ys) ends.push_back({x, y});
      for (double y : cutY) ends.push_back({x, y});
    }
    for (double y : cutY)
      for (double x : xs) ends.push_back({x, y});
    for (const auto& [x, y] : ends) {
      const double expected = dsmHeight(l.dsm, x, y);
      std::vector<double> seen;
      for (const auto& t : tiles)
        for (const Vec3& p : t.mesh.positions)
          if (p.x == x && p.y == y) seen.push_back(p.z);
      for (double z : seen) {
        EXPECT_NEAR(z, expected, 1e-9) << "seed " << seed << " end (" << x << ", " << y << ")";
        EXPECT_EQ(z, seen.front()) << "seed " << seed << ": tiles disagree at (" << x << ", " << y << ")";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200);
}

}  // namespace
}  // namespace landmesh

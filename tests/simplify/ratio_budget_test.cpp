#include "landmesh/simplify/ratio_budget.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "simplify_test_support.hpp"

namespace landmesh {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The count allocateRatioBudget uses at rung k of a curve.
int64_t counted(const TileErrorCurve& c, std::size_t k) {
  const int64_t greedy = c.triangles[k] >= 0 ? c.triangles[k] : c.capTriangles;
  return std::max<int64_t>(1, std::llround(kRatioHeapShare * double(greedy)));
}
int64_t totalAt(const std::vector<TileErrorCurve>& curves, std::size_t k) {
  int64_t t = 0;
  for (const auto& c : curves) t += counted(c, k);
  return t;
}

// A curve that needs `scale` triangles per metre^-1 of error: count(e) = scale / e (at least 2).
TileErrorCurve inverseCurve(double scale, int64_t cap = 0) {
  TileErrorCurve c;
  const auto& ladder = ratioBudgetLadder();
  for (double e : ladder) {
    const int64_t n = std::max<int64_t>(2, std::llround(scale / e));
    c.triangles.push_back(cap > 0 && n > cap ? -1 : n);
  }
  c.capTriangles = cap > 0 ? cap : c.triangles.back();
  c.capError = cap > 0 ? scale / double(cap) : 0;
  return c;
}

TEST(RatioBudget, LadderDescendsFromKilometresToACentimetreInSixteenthsOfAnOctave) {
  const auto& l = ratioBudgetLadder();
  ASSERT_GT(l.size(), 200u);
  EXPECT_EQ(l.front(), 4096.0);
  EXPECT_GE(l.back(), 0.01);
  EXPECT_LT(l.back(), 0.01 * std::exp2(1.0 / 16));
  for (std::size_t k = 1; k < l.size(); ++k) EXPECT_NEAR(l[k - 1] / l[k], std::exp2(1.0 / 16), 1e-12);
}

// The rough tile gets the triangles the smooth one does not need, and both
// end at one bound: the smallest rung whose targets fit the budget.
TEST(RatioBudget, RoughTilesTakeWhatSmoothOnesDoNotNeedAtOneBound) {
  const std::vector<TileErrorCurve> curves = {inverseCurve(100), inverseCurve(10000)};
  const int64_t budget = 5000;
  const RatioAllocation a = allocateRatioBudget(curves, budget);
  ASSERT_EQ(a.tiles.size(), 2u);
  EXPECT_LE(a.triangles, budget);
  EXPECT_EQ(a.triangles, a.tiles[0].triangles + a.tiles[1].triangles);
  EXPECT_GE(a.triangles, budget * 15 / 16);
  EXPECT_GT(a.tiles[1].triangles, 50 * a.tiles[0].triangles);
  EXPECT_EQ(a.tiles[0].bound, a.bound);
  EXPECT_EQ(a.tiles[1].bound, a.bound);
  // The next rung down would not fit.
  const auto& l = ratioBudgetLadder();
  const std::size_t k = std::size_t(std::find(l.begin(), l.end(), a.bound) - l.begin());
  ASSERT_LT(k + 1, l.size());
  EXPECT_GT(totalAt(curves, k + 1), budget);
  // Near what an even share of error would need: 10100 / e * share = budget.
  EXPECT_NEAR(a.bound, kRatioHeapShare * 10100.0 / budget, 0.05 * a.bound);
}

// A tile whose curve stopped at its cap above the chosen rung keeps its
// cap's share and says the error it left.
TEST(RatioBudget, ACappedTileKeepsItsCapAndTheErrorItLeft) {
  const std::vector<TileErrorCurve> curves = {inverseCurve(100), inverseCurve(1e6, 2000)};
  const RatioAllocation a = allocateRatioBudget(curves, 3000);
  EXPECT_EQ(a.tiles[1].triangles, std::llround(kRatioHeapShare * 2000));
  EXPECT_EQ(a.tiles[1].bound, std::max(1e6 / 2000, a.bound));
  EXPECT_GT(a.tiles[1].bound, a.bound);
  EXPECT_TRUE(cappedAbove(curves[1], a.bound));
  EXPECT_FALSE(cappedAbove(curves[0], a.bound));
}

// When even the coarsest rung exceeds the budget (nodata outlines), it is
// taken: the targets are the least the curves allow.
TEST(RatioBudget, ABudgetBelowEveryRungTakesTheCoarsest) {
  const std::vector<TileErrorCurve> curves = {inverseCurve(1e7), inverseCurve(1e7)};
  const RatioAllocation a = allocateRatioBudget(curves, 10);
  EXPECT_EQ(a.bound, ratioBudgetLadder().front());
  EXPECT_EQ(a.triangles, totalAt(curves, 0));
}

// Random monotone curves and budgets: the targets fit the budget (or take
// the coarsest rung), the next rung would not, and the order of the tiles
// does not matter.
TEST(RatioBudget, RandomCurvesFitTheBudgetAtTheSmallestRung) {
  std::mt19937 rng(11);
  const auto& l = ratioBudgetLadder();
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<TileErrorCurve> curves(1 + rng() % 12);
    for (auto& c : curves) {
      int64_t n = 2 + rng() % 4;
      const int64_t cap = rng() % 3 == 0 ? 50 + int64_t(rng() % 5000) : 0;
      for (std::size_t k = 0; k < l.size(); ++k) {
        n += rng() % 3 == 0 ? int64_t(rng() % 40) : 0;
        c.triangles.push_back(cap > 0 && n > cap ? -1 : n);
      }
      c.capTriangles = cap > 0 ? cap : n;
      c.capError = cap > 0 ? 0.5 : 0;
    }
    const int64_t budget = int64_t(rng() % 20000);
    const RatioAllocation a = allocateRatioBudget(curves, budget);
    const std::size_t k = std::size_t(std::find(l.begin(), l.end(), a.bound) - l.begin());
    ASSERT_LT(k, l.size());
    EXPECT_GE(a.triangles, totalAt(curves, k));
    if (k > 0) EXPECT_LE(a.triangles, budget);
    // What is left is within a sixteenth of the growth to the next rung.
    if (k > 0 && k + 1 < l.size())
      EXPECT_LE(budget - a.triangles, (totalAt(curves, k + 1) - totalAt(curves, k)) / 16 + int64_t(curves.size()));
    if (a.triangles <= budget && k + 1 < l.size()) EXPECT_GT(totalAt(curves, k + 1), budget) << trial;
    std::vector<TileErrorCurve> reversed(curves.rbegin(), curves.rend());
    const RatioAllocation b = allocateRatioBudget(reversed, budget);
    EXPECT_EQ(b.bound, a.bound);
    for (std::size_t i = 0; i < curves.size(); ++i)
      EXPECT_EQ(b.tiles[curves.size() - 1 - i].triangles, a.tiles[i].triangles);
  }
}

// A tile's curve is greedy insertion's own count: at a rung, the triangles
// greedy insertion run to that bound ends with (the core is the whole
// window here, so no share scales it); counts grow down the ladder; the
// cap stops it.
TEST(RatioBudget, CurveIsWhatGreedyInsertionNeedsForEachError) {
  const HeightGrid g = test::townWindow(160, 0.0);
  const Rect whole{g.xs.front() - 0.1, g.ys.back() - 0.1, g.xs.back() + 0.1, g.ys.front() + 0.1};
  const double ratio = 0.05;
  const TileErrorCurve c = measureErrorCurve(g, whole, ratio, {kRatioSecondCap, 0.0});
  const auto& l = ratioBudgetLadder();
  ASSERT_EQ(c.triangles.size(), l.size());
  int64_t last = 0;
  std::size_t reached = 0;
  for (std::size_t k = 0; k < l.size(); ++k) {
    if (c.triangles[k] < 0) continue;
    EXPECT_GE(c.triangles[k], last);
    last = c.triangles[k];
    ++reached;
  }
  EXPECT_GT(reached, l.size() / 2);
  for (double e : {8.0, 2.0, 0.5}) {
    const std::size_t k = std::size_t(std::lower_bound(l.begin(), l.end(), e, std::greater<double>()) - l.begin());
    ASSERT_GE(c.triangles[k], 0);
    GreedyInsertionOptions o;
    o.bound = l[k] + 1e-9;  // greedy insertion stops at top <= bound - 1e-9
    o.stepTolerance = greedyStepTolerance(kRatioBulkBound);
    TileMesh m;
    ASSERT_TRUE(greedyInsertionFromGrid(g, &m, o));
    // (Not exactly: a large triangle's scan samples its rows where one is
    // over the bound, so the insertions' order depends on the bound.)
    EXPECT_NEAR(double(c.triangles[k]), double(m.triangles.size()), 0.15 * double(m.triangles.size())) << e;
  }
  // A small cap stops the curve early, with the error it left.
  const TileErrorCurve capped = measureErrorCurve(g, whole, ratio, {kRatioFirstCap, 0.0});
  EXPECT_LE(capped.capTriangles, std::llround(kRatioFirstCap * ratio * gridTriangleCount(g)) + 4);
  EXPECT_GT(capped.capError, 0.0);
  EXPECT_EQ(capped.triangles.back(), -1);
  EXPECT_TRUE(cappedAbove(capped, 0.05));
  // Where greedy insertion cannot run: the even share everywhere.
  const HeightGrid tiny = test::makeGrid(2, 2, 1.0, [](int, int) { return 0.f; });
  const TileErrorCurve even = measureErrorCurve(tiny, {-kInf, -kInf, kInf, kInf}, 0.5, {});
  for (int64_t t : even.triangles) EXPECT_EQ(t, 1);
}

// Next to nodata greedy insertion starts from the exact outline cells and
// blocks of two triangles: the curve counts about one triangle per outline
// pixel for that start, not its whole count.
TEST(RatioBudget, NodataStartCountsItsOutlineNotItsBlocks) {
  // A flat window with one square pond: the start has many blocks around
  // it, the outline is the pond's perimeter.
  const HeightGrid g = test::makeGrid(200, 200, 1.0, [](int i, int j) {
    return (i >= 80 && i < 120 && j >= 80 && j < 120) ? NAN : 1.0f;
  });
  const Rect whole{-1, -1, 201, 201};
  GreedyInsertionStats st;
  GreedyInsertionOptions o;
  o.bound = 0.01;
  TileMesh m;
  ASSERT_TRUE(greedyInsertionFromGrid(g, &m, o, &st));
  const TileErrorCurve c = measureErrorCurve(g, whole, 0.01, {});
  const int64_t outline = 4 * 40 + 4 * 0;  // valid pixels beside the pond (no diagonal neighbours counted)
  EXPECT_GT(st.startTriangles, outline);
  EXPECT_EQ(c.triangles.front(), std::max<int64_t>(outline, 2));
}

}  // namespace
}  // namespace landmesh

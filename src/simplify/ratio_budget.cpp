#include "landmesh/simplify/ratio_budget.hpp"

#include <algorithm>
#include <cmath>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/stage_schedule.hpp"

namespace landmesh {

namespace {
constexpr double kLadderTop = 4096.0;   // metres
constexpr double kLadderFloor = 0.01;   // metres
constexpr int kStepsPerOctave = 16;
constexpr double kShareSteps = 16;

// Valid pixels with a nodata pixel beside them (4-neighbours).
int64_t outlinePixels(const HeightGrid& g) {
  int64_t n = 0;
  auto hole = [&](int i, int j) { return std::isnan(g.z[g.index(i, j)]); };
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      n += !hole(i, j) && ((i > 0 && hole(i - 1, j)) || (i + 1 < g.width && hole(i + 1, j)) ||
                           (j > 0 && hole(i, j - 1)) || (j + 1 < g.height && hole(i, j + 1)));
  return n;
}

}  // namespace

const std::vector<double>& ratioBudgetLadder() {
  static const std::vector<double> ladder = [] {
    std::vector<double> l;
    for (int k = 0;; ++k) {
      const double e = kLadderTop * std::exp2(-double(k) / kStepsPerOctave);
      if (e < kLadderFloor) break;
      l.push_back(e);
    }
    return l;
  }();
  return ladder;
}

TileErrorCurve measureErrorCurve(const HeightGrid& grid, const Rect& core, double ratio, const CurveLimits& limits) {
  const std::vector<double>& ladder = ratioBudgetLadder();
  TileErrorCurve curve;
  const int64_t windowTriangles = gridTriangleCount(grid);
  const int64_t coreTriangles = gridTrianglesInCore(grid, core);
  const int64_t evenShare = std::llround(ratio * double(coreTriangles));
  curve.triangles.assign(ladder.size(), evenShare);
  curve.capTriangles = evenShare;
  if (windowTriangles == 0 || coreTriangles == 0) return curve;
  const double share = double(coreTriangles) / double(windowTriangles);
  auto inCore = [&](int64_t window) { return std::min<int64_t>(coreTriangles, std::llround(share * double(window))); };

  GreedyInsertionOptions o;
  o.bound = std::max(limits.floor, kLadderFloor);
  const double cap = std::max(1.0, std::ceil(limits.capShare * ratio * double(coreTriangles)));
  o.maxAddedTriangles = std::max<int64_t>(2, std::llround(cap / share));  // on top of the start (see below)
  o.stepTolerance = greedyStepTolerance(kRatioBulkBound);
  o.curveBounds = &ladder;
  TileMesh mesh;
  GreedyInsertionStats stats;
  if (!greedyInsertionFromGrid(grid, &mesh, o, &stats)) return curve;  // the even share at every rung
  // Next to nodata greedy insertion starts from the grid's own cells (the
  // exact outline) and blocks of two triangles, many more than the heap
  // ends with: the start counts what the outline keeps, about a triangle
  // per outline pixel (a lidar void's outline turns at nearly every one),
  // and the insertions on top of it.
  const int64_t start = inCore(stats.startTriangles);
  const int64_t lift = start - std::min(start, std::max<int64_t>(inCore(outlinePixels(grid)), 2));
  auto counted = [&](int64_t window) { return std::max<int64_t>(inCore(window) - lift, 1); };
  for (std::size_t k = 0; k < ladder.size(); ++k)
    curve.triangles[k] = stats.curveTriangles[k] < 0 ? -1 : counted(stats.curveTriangles[k]);
  curve.capTriangles = counted(int64_t(mesh.triangles.size()));
  curve.capError = stats.maxError;
  return curve;
}

bool cappedAbove(const TileErrorCurve& curve, double bound) {
  return !curve.triangles.empty() && curve.capError > bound;
}

RatioAllocation allocateRatioBudget(const std::vector<TileErrorCurve>& curves, int64_t budget) {
  const std::vector<double>& ladder = ratioBudgetLadder();
  // What the heap keeps at a rung: kRatioHeapShare of greedy insertion's.
  auto count = [](const TileErrorCurve& c, std::size_t k) {
    const int64_t greedy = k < c.triangles.size() && c.triangles[k] >= 0 ? c.triangles[k] : c.capTriangles;
    return std::max<int64_t>(1, std::llround(kRatioHeapShare * double(greedy)));
  };
  auto total = [&](std::size_t k) {
    int64_t sum = 0;
    for (const TileErrorCurve& c : curves) sum += count(c, k);
    return sum;
  };
  // Counts grow down the ladder (a smaller error is first reached later):
  // the last rung within the budget, found by bisection.
  std::size_t lo = 0, hi = ladder.size();  // lo ends at the first rung whose total is over the budget
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (total(mid) <= budget) lo = mid + 1;
    else hi = mid;
  }
  const std::size_t k = lo == 0 ? 0 : lo - 1;
  // What is left below the next rung goes to the tiles that rung would
  // grow, by the same share of their growth (in sixteenths, so that a small
  // change of one tile seldom moves the others' targets): a surface whose
  // error falls off a cliff (noise of one amplitude) still spends its
  // budget, on its lower errors.
  const int64_t atK = total(k);
  double share = 0;
  if (k + 1 < ladder.size() && atK < budget) {
    const int64_t growth = total(k + 1) - atK;
    if (growth > 0) share = std::floor(kShareSteps * double(budget - atK) / double(growth)) / kShareSteps;
  }
  RatioAllocation a;
  a.bound = ladder[k];
  a.tiles.reserve(curves.size());
  for (const TileErrorCurve& c : curves) {
    const bool capped = k >= c.triangles.size() || c.triangles[k] < 0;
    const int64_t here = count(c, k);
    const int64_t more = k + 1 < ladder.size() ? count(c, k + 1) - here : 0;
    a.tiles.push_back({here + static_cast<int64_t>(std::floor(share * double(more))),
                       capped ? std::max(c.capError, ladder[k]) : ladder[k]});
    a.triangles += a.tiles.back().triangles;
  }
  return a;
}

}  // namespace landmesh

// Step 3's target under --ratio: one budget for the whole raster, shared
// out so that every tile ends near one common vertical error.
//
// A share per tile (ratio times its grid triangles) spends as much on a
// flat field as on a block of towers: the rough tiles end with errors
// several times the smooth ones', and over what greedy insertion over the
// whole raster would leave. Instead a pass before the run measures, per tile,
// how many triangles greedy insertion needs for each error of a fine
// ladder (its error curve); the run's bound is the smallest error of the
// ladder at which the tiles' targets (a fixed share of those counts, what
// the heap needs for the same error) add up to at most the budget, and
// each tile gets its target there. A tile is then simplified
// to that count, the heap first at that bound (stage_schedule.hpp), and
// its seams refined to it after stitching.
//
// Everything here is a pure function of the curves, so the allocation is
// the same for any thread count, shard or resume. What is left below the
// next rung is shared in sixteenths: a small change of one tile moves the
// others' targets only when it moves the run's bound or that share by a
// whole step.
//
// Units: metres for errors; triangles are those of a tile's core, as
// report.json counts them.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// The errors the curves are sampled at (metres, descending: 4096 m down to
// 1 cm in steps of 2^(1/16), 4.4 %).
const std::vector<double>& ratioBudgetLadder();

// A tile's error curve: triangles[k] is its core's triangle count when
// greedy insertion's largest error first reached ladder[k], -1 where the
// insertions stopped at the cap first (capTriangles, with capError still
// left).
struct TileErrorCurve {
  std::vector<int64_t> triangles;
  int64_t capTriangles = 0;
  double capError = 0;
};

// Where a curve stops: at `floor` metres of error, or when the core holds
// capShare times the tile's even share (ratio times its core's grid
// triangles), whichever comes first. The pass measures every tile to
// kRatioFirstCap first, then again, down to the bound those curves give
// and to kRatioSecondCap, the tiles that reached their cap above it: a
// rough tile costs the pass what its triangles cost, a smooth one little.
inline constexpr double kRatioFirstCap = 2.0;
inline constexpr double kRatioSecondCap = 64.0;
struct CurveLimits {
  double capShare = kRatioFirstCap;
  double floor = 0.0;  // metres (the ladder's last rung at least)
};

// Greedy insertions (greedy_insertion.hpp) on `grid`, a tile's mesh window,
// until `limits` stop them (the core: `core`, half-open, raster frame; its
// count is the window's scaled by the share of the grid's triangles whose
// centroid lies in it). Next to nodata the start triangulation counts
// about one triangle per outline pixel (what the heap keeps of it). A
// window greedy insertion cannot take (under 3 x 3, unevenly spaced
// centres) gets its even share at every rung. Deterministic; does not
// throw except on allocation failure.
TileErrorCurve measureErrorCurve(const HeightGrid& grid, const Rect& core, double ratio, const CurveLimits& limits);

// Whether a tile's curve stopped at its cap above `bound` metres: its count
// there is only a lower bound.
bool cappedAbove(const TileErrorCurve& curve, double bound);

// The heap (qem) meets a bound with fewer triangles than greedy insertion
// does: a tile's target at a rung is this share of its curve's count there
// (about what error mode's heap keeps of greedy insertion's mesh on lidar;
// a lower share gives a lower bound for the budget, as long as the heap
// still reaches its targets within it).
inline constexpr double kRatioHeapShare = 0.65;

struct TileBudget {
  int64_t triangles = 0;  // the core's target
  double bound = 0;       // metres: the error the heap runs at first and the seams are refined to
};
struct RatioAllocation {
  double bound = 0;            // metres: the run's common error (the ladder rung chosen)
  int64_t triangles = 0;       // the sum of the tiles' targets (at most `budget`, unless the coarsest rung exceeds it)
  std::vector<TileBudget> tiles;  // in the curves' order
};

// The largest ladder index k (smallest error) at which the tiles' targets
// (kRatioHeapShare of their curves' counts) add up to at most `budget`,
// and each tile's target and bound there: the rung, or for a tile whose
// cap came first, its cap's share and the error the cap left. What the
// budget leaves below the next rung is shared out in sixteenths of each
// tile's growth to it.
// Where even the coarsest rung exceeds the budget (nodata outlines), that
// rung. Pure.
RatioAllocation allocateRatioBudget(const std::vector<TileErrorCurve>& curves, int64_t budget);

}  // namespace landmesh
